// The first-level design matrix against its oracles: nipy 0.5's own design (SPM's HRF, cosine
// and polynomial drift, at nipy's oversampling of 16) and, where nipy's kernels differ from
// nilearn's (Glover, the derivatives), nilearn's definitions evaluated with scipy
// (tests/oracle/nipy_design.py). Then events.tsv as BIDS writes it, and bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "boldray/model/confounds.h"
#include "boldray/model/design.h"
#include "support/test_support.h"

namespace boldray::model {
namespace {

/// Two trial types, blocks and events of no duration, a modulated one, one past the run's end.
std::vector<Event> someEvents() {
  return {{20, 20, 1, "motor", 2},  {60, 20, 1, "motor", 3},    {100, 10, 2, "faces", 4},
          {30, 0, 1, "faces", 5},   {141.3, 0, 1, "faces", 6},  {250.5, 12, 1, "motor", 7},
          {400, 20, 1, "motor", 8}, {-10, 25, 0.5, "faces", 9}, {900, 1, 1, "motor", 10}};
}

/// The oracle's columns for the design of `events` on `n` volumes `tr` apart.
nlohmann::json oracle(const std::vector<Event>& events, std::int64_t n, double tr,
                      const std::string& hrf, const DesignSpec& spec) {
  nlohmann::json j = {{"tr", tr},
                      {"n", n},
                      {"hrf", hrf},
                      {"drift", driftNames()[static_cast<std::size_t>(spec.drift)]},
                      {"high_pass", spec.highPassHz},
                      {"order", spec.driftOrder},
                      {"oversampling", spec.oversampling},
                      {"events", nlohmann::json::array()}};
  for (const Event& e : events)
    j["events"].push_back({e.onsetSeconds, e.durationSeconds, e.amplitude, e.trialType});
  const std::string path = test::scratchDir("design_oracle") + "/spec.json";
  std::ofstream(path) << j.dump();
  return test::pythonOracle("nipy_design.py", "'" + path + "'");
}

/// Column `name` of ours equals `expected` within `relative` of its largest magnitude.
void expectColumn(const DesignMatrix& d, const std::string& name, const nlohmann::json& expected,
                  double relative = 1e-6) {
  const std::vector<double>& ours = d.columns.at(d.columnIndex(name));
  const std::vector<double> theirs = expected.get<std::vector<double>>();
  ASSERT_EQ(ours.size(), theirs.size()) << name;
  double scale = 0;
  for (double v : theirs) scale = std::max(scale, std::abs(v));
  ASSERT_GT(scale, 0) << name << ": an empty column cannot tell anything";
  for (std::size_t t = 0; t < ours.size(); ++t)
    ASSERT_NEAR(ours[t], theirs[t], relative * scale) << name << " at time point " << t;
}

TEST(Design, SpmResponseAndCosineDriftEqualNipysDesign) {
  DesignSpec spec;
  spec.oversampling = 16;
  const DesignMatrix d = makeDesign(someEvents(), 160, 2.0, spec);
  const nlohmann::json o = oracle(someEvents(), 160, 2.0, "spm", spec);
  EXPECT_EQ(d.names, (std::vector<std::string>{"faces", "motor", "cosine01", "cosine02", "cosine03",
                                               "cosine04", "cosine05", "constant"}));
  expectColumn(d, "faces", o["nipy"]["faces"]);
  expectColumn(d, "motor", o["nipy"]["motor"]);
  // nipy keeps one cosine fewer than SPM and nilearn (floor(2 n f TR) − 1: 4, not 5, here).
  for (int k = 1; k <= 4; ++k)
    expectColumn(d, "cosine0" + std::to_string(k), o["nipy"]["drift_" + std::to_string(k)]);
  for (int k = 1; k <= 5; ++k)
    expectColumn(d, "cosine0" + std::to_string(k), o["nilearn"]["cosine0" + std::to_string(k)]);
  expectColumn(d, "constant", o["nipy"]["constant"]);
  EXPECT_EQ(d.kinds.front(), ColumnKind::Task);
  EXPECT_EQ(d.kinds.back(), ColumnKind::Constant);
}

TEST(Design, PolynomialDriftEqualsNipysOnAnotherRun) {
  DesignSpec spec;
  spec.oversampling = 16;
  spec.drift = Drift::Polynomial;
  spec.driftOrder = 3;
  const DesignMatrix d = makeDesign(someEvents(), 97, 1.0, spec);
  const nlohmann::json o = oracle(someEvents(), 97, 1.0, "spm", spec);
  for (const char* name : {"faces", "motor", "drift_1", "drift_2", "drift_3", "constant"})
    expectColumn(d, name, o["nipy"][name]);
}

TEST(Design, DerivativesAndGloverEqualNilearnsDefinitions) {
  for (const std::string hrf :
       {"spm+derivative", "spm+derivative+dispersion", "glover", "glover+derivative"}) {
    for (int oversampling : {16, 50}) {
      DesignSpec spec;
      spec.hrf = hrfFromName(hrf);
      spec.oversampling = oversampling;
      const DesignMatrix d = makeDesign(someEvents(), 120, 1.5, spec);
      const nlohmann::json o = oracle(someEvents(), 120, 1.5, hrf, spec);
      std::size_t compared = 0;
      for (const auto& [name, column] : o["nilearn"].items()) {
        SCOPED_TRACE(hrf + " ×" + std::to_string(oversampling));
        expectColumn(d, name, column);
        ++compared;
      }
      EXPECT_EQ(compared + 1, d.columnCount()) << hrf;  // every column but the constant
    }
  }
}

TEST(Design, DerivativesAreOrthogonalToTheirResponse) {
  DesignSpec spec;
  spec.hrf = Hrf::SpmDerivativeDispersion;
  const DesignMatrix d = makeDesign(someEvents(), 160, 2.0, spec);
  const auto dot = [&](const std::string& a, const std::string& b) {
    const auto &x = d.columns[d.columnIndex(a)], &y = d.columns[d.columnIndex(b)];
    double s = 0;
    for (std::size_t t = 0; t < x.size(); ++t) s += x[t] * y[t];
    return s;
  };
  EXPECT_NEAR(dot("motor", "motor_derivative"), 0, 1e-9 * dot("motor", "motor"));
  EXPECT_NEAR(dot("motor", "motor_dispersion"), 0, 1e-9 * dot("motor", "motor"));
  EXPECT_NEAR(dot("motor_derivative", "motor_dispersion"), 0, 1e-9 * dot("motor", "motor"));
  EXPECT_GT(dot("motor_derivative", "motor_derivative"), 0);
}

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = test::scratchDir("events_" + name) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Events, ABidsFileWithTrialTypesModulationAndNa) {
  const std::string path = writeText("sub-01_task-x_events.tsv",
                                     "onset\tduration\ttrial_type\tmodulation\tresponse_time\r\n"
                                     "0\t20\tfaces\t1\tn/a\r\n10.5\tn/a\thouses\tn/a\t0.3\r\n"
                                     "40\t20\tfaces\t2.5\t0.4\r\n\r\n60\t0\tn/a\t1\t1\r\n");
  const std::vector<Event> events = readEventsTsv(path);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[1], (Event{10.5, 0, 1, "houses", 3}));
  EXPECT_EQ(events[2], (Event{40, 20, 2.5, "faces", 4}));
  EXPECT_EQ(events[3].trialType, kDefaultTrialType);
  EXPECT_EQ(trialTypes(events), (std::vector<std::string>{"faces", "houses", "task"}));
}

TEST(Events, WithoutTrialTypesAllAreOneRegressor) {
  const std::string path = writeText("events.tsv", "onset\tduration\n0\t20\n40\t20\n");
  const DesignMatrix d = makeDesign(readEventsTsv(path), 60, 2.0, {});
  EXPECT_EQ(d.names.front(), "task");
  EXPECT_EQ(d.kinds[1], ColumnKind::Drift);
}

TEST(Events, BadFilesNameTheFileTheLineAndTheColumn) {
  const auto error = [](const std::string& name, const std::string& text) {
    try {
      readEventsTsv(writeText(name, text));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error("a.tsv", "onset\tdurations\n0\t1\n").find("a.tsv: no 'duration' column"),
            std::string::npos);
  EXPECT_NE(error("b.tsv", "onset\tduration\n0\t1\nten\t2\n").find("b.tsv:3: onset 'ten'"),
            std::string::npos);
  EXPECT_NE(error("c.tsv", "onset\tduration\n0\t-1\n").find("c.tsv:2: duration must not"),
            std::string::npos);
  EXPECT_NE(error("d.tsv", "onset\tduration\n0\n").find("d.tsv:2: 1 columns, the header has 2"),
            std::string::npos);
  EXPECT_NE(error("e.tsv", "onset\tduration\n").find("e.tsv: no events"), std::string::npos);
  EXPECT_NE(error("f.tsv", "onset\tduration\tmodulation\n1\t2\tx\n").find("f.tsv:2: modulation"),
            std::string::npos);
}

TEST(Events, ThosePastTheRunsEndAreNamedByLine) {
  Warnings warnings;
  warnEventsPastTheEnd(someEvents(), 320, "events.tsv", warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("2 events start after the run's end (320.0 s)"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("lines 8, 10"), std::string::npos) << warnings[0];
}

TEST(Events, BlocksAreTaskEventsAfterEachRest) {
  const std::vector<Event> blocks = blockEvents(20, 20, 0, 100);
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks[0].onsetSeconds, 20);
  EXPECT_EQ(blocks[1].onsetSeconds, 60);
  EXPECT_EQ(blocks[1].durationSeconds, 20);
}

TEST(Design, BadRunsAreRefusedWithWhatToDo) {
  const auto error = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error([] { makeDesign(someEvents(), 100, 0, {}); }).find("give --tr"),
            std::string::npos);
  DesignSpec fast;
  fast.highPassHz = 0.3;
  EXPECT_NE(error([&] { makeDesign(someEvents(), 100, 2, fast); }).find("Nyquist"),
            std::string::npos);
  Confounds shorter{{"trans_x"}, {std::vector<double>(99)}};
  EXPECT_NE(error([&] {
              makeDesign(someEvents(), 100, 2, {}, shorter);
            }).find("confound 'trans_x' has 99 rows, the run 100 time points"),
            std::string::npos);
  EXPECT_NE(error([] { hrfFromName("canonical"); }).find("spm, spm+derivative"), std::string::npos);
  const DesignMatrix d = makeDesign(someEvents(), 100, 2, {});
  EXPECT_NE(error([&] { d.columnIndex("house"); }).find("(faces, motor, cosine01"),
            std::string::npos);
}

TEST(Design, TheTsvHasAHeaderAndARowPerTimePoint) {
  const DesignMatrix d = makeDesign(someEvents(), 100, 2, {});
  const std::string path = test::scratchDir("design_tsv") + "/design.tsv";
  writeDesignTsv(path, d);
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("faces\tmotor\tcosine01", 0), 0u) << header;
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 100);
}

TEST(Confounds, FmriprepColumnsByNameAndPresetWithNaRows) {
  std::string text =
      "global_signal\ttrans_x\ttrans_y\ttrans_z\trot_x\trot_y\trot_z\t"
      "trans_x_derivative1\tcsf\n";
  for (int t = 0; t < 5; ++t) {
    text += std::to_string(100 + t);
    for (int m = 0; m < 6; ++m) text += "\t" + std::to_string(0.1 * (t + m));
    text += t == 0 ? "\tn/a" : "\t" + std::to_string(0.5 * t);
    text += "\t" + std::to_string(3 - t) + "\n";
  }
  const std::string path = writeText("sub-01_desc-confounds_timeseries.tsv", text);
  const Confounds c = readConfounds(path, {"motion6", "trans_x_derivative1", "csf"}, 5);
  ASSERT_EQ(c.names.size(), 8u);
  EXPECT_EQ(c.names.front(), "trans_x");
  EXPECT_EQ(c.names[5], "rot_z");
  EXPECT_NEAR(c.columns[1][2], 0.1 * (2 + 1), 1e-12);  // trans_y at time point 2
  // The n/a of the derivative's first row: the mean of its other rows (0.5, 1, 1.5, 2).
  EXPECT_NEAR(c.columns[6][0], 1.25, 1e-12);
  EXPECT_NEAR(c.columns[6][3], 1.5, 1e-12);
  EXPECT_NEAR(c.columns[7][4], -1, 1e-12);
  EXPECT_EQ(confoundColumnNames({"motion24"}).size(), 24u);
  EXPECT_EQ(confoundColumnNames({"motion24"})[23], "rot_z_derivative1_power2");
  // In the design: after the task, before the drift.
  const DesignMatrix d = makeDesign(someEvents(), 5, 2.0, {}, c);
  EXPECT_EQ(d.names[2], "trans_x");
  EXPECT_EQ(d.kinds[2], ColumnKind::Confound);
  EXPECT_EQ(d.names.back(), "constant");
}

TEST(Confounds, BadFilesNameWhatIsWrong) {
  const std::string path =
      writeText("confounds.tsv", "trans_x\ttrans_y\n0.1\t0.2\n0.3\tx\n0.5\t0.6\n");
  const auto error = [&](const std::vector<std::string>& columns, std::int64_t rows) {
    try {
      readConfounds(path, columns, rows);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error({"motion6"}, 3).find("confounds.tsv: no column trans_z, rot_x, rot_y, rot_z"),
            std::string::npos);
  EXPECT_NE(error({"trans_x"}, 4).find("confounds.tsv: 3 rows, the run has 4 time points"),
            std::string::npos);
  EXPECT_NE(error({"trans_y"}, 3).find("confounds.tsv:3: trans_y 'x' is not a number"),
            std::string::npos);
  EXPECT_EQ(error({"trans_x"}, 3), "accepted");
}

}  // namespace
}  // namespace boldray::model
