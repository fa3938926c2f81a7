// The picture words of `boldray render`, parsed again and again by one parser (the web page's
// way) and once each by a fresh one: the same options.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"
#include "support/test_support.h"

namespace boldray::frontend {
namespace {

using Words = std::vector<std::string>;

void expectSame(const PictureOptions& a, const PictureOptions& b) {
  EXPECT_EQ(a.view.view.azimuthDeg, b.view.view.azimuthDeg);
  EXPECT_EQ(a.view.view.elevationDeg, b.view.view.elevationDeg);
  EXPECT_EQ(a.view.view.zoom, b.view.view.zoom);
  EXPECT_EQ(a.view.size, b.view.size);
  EXPECT_EQ(a.view.clipPlanes, b.view.clipPlanes);
  EXPECT_EQ(a.view.panMm, b.view.panMm);
  EXPECT_EQ(a.appearance.shading, b.appearance.shading);
  EXPECT_EQ(a.appearance.functionalColormap, b.appearance.functionalColormap);
  EXPECT_EQ(a.shot.time, b.shot.time);
  EXPECT_EQ(a.shot.mode, b.shot.mode);
}

TEST(CommandLine, AParserUsedAgainKeepsNothingOfTheWordsBefore) {
  PictureWordsParser parser;
  const Words first = {"--azimuth",  "30",     "--clip", "1,0,0,5",     "--shading",
                       "--time",     "4",      "--pan",  "3,4",         "--mode",
                       "functional", "--size", "64x48",  "--func-cmap", "hot"};
  const PictureOptions once = parser.parse(first);
  EXPECT_EQ(once.view.view.azimuthDeg, 30);
  ASSERT_EQ(once.view.clipPlanes.size(), 1u);
  EXPECT_TRUE(once.appearance.shading);
  EXPECT_EQ(once.shot.time, 4.0);
  expectSame(once, parsePictureWords(first));

  const Words second = {"--elevation", "10"};
  const PictureOptions again = parser.parse(second);
  EXPECT_EQ(again.view.view.elevationDeg, 10);
  EXPECT_EQ(again.view.view.azimuthDeg, 0);
  EXPECT_TRUE(again.view.clipPlanes.empty());
  EXPECT_FALSE(again.appearance.shading);
  EXPECT_FALSE(again.shot.time.has_value());
  expectSame(again, parsePictureWords(second));
}

TEST(CommandLine, AParserThatRefusedAWordParsesTheNextWordsWhole) {
  PictureWordsParser parser;
  try {
    parser.parse({"--azimuth", "30", "--elevation", "95"});
    ADD_FAILURE() << "took an elevation above 89.9";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--elevation"), std::string::npos) << e.what();
  }
  const Words next = {"--zoom", "2"};
  const PictureOptions o = parser.parse(next);
  EXPECT_EQ(o.view.view.zoom, 2);
  EXPECT_EQ(o.view.view.azimuthDeg, 0);
  expectSame(o, parsePictureWords(next));
}

/// A value of `row`'s option other than its default, by its type in the table. A new list
/// option needs its value here (the test fails naming it until it has one).
Words nonDefaultWords(const nlohmann::json& row) {
  const std::string name = "--" + row["name"].get<std::string>(), type = row["type"];
  const std::string existing = test::testSourceDir() + "/CMakeLists.txt";  // --events checks
  if (type == "flag") return {name};
  if (type == "number") return {name, "0.75"};  // inside every option's range, no default
  if (type == "integer") return {name, "6"};    // a connectivity too
  if (type == "text") return {name, existing};
  if (type == "size") return {name, "64x48"};
  if (type == "pair") return {name, "0.25,0.75"};
  if (type == "choice")
    for (const auto& c : row["choices"])
      if (c != row["default"]) return {name, c.get<std::string>()};
  const std::map<std::string, Words> lists = {
      {"--blocks", {"--blocks", "30,20,4"}},
      {"--confound-columns", {"--confound-columns", "trans_x,motion24"}},
      {"--background", {"--background", "0.25,0.5,0.75"}},
      {"--clip", {"--clip", "1,0,0,5", "--clip", "0,0.5,1,-2.5"}}};
  if (lists.count(name)) return lists.at(name);
  ADD_FAILURE() << name << ": no test value for its type " << type;
  return {};
}

TEST(OptionSchema, EveryOptionParsedWrittenAndParsedAgainIsTheSame) {
  const auto table = nlohmann::json::parse(optionTableJson());
  ASSERT_GT(table.size(), 45u);
  EXPECT_TRUE(optionsToWords(engine::LoadOptions{}).empty());
  EXPECT_TRUE(optionsToWords(PictureOptions{}).empty());
  Words allLoad, allPicture;
  for (const auto& row : table) {
    const Words words = nonDefaultWords(row);
    const bool load = row["group"] == "load";
    SCOPED_TRACE(row.dump());
    if (load) {
      const engine::LoadOptions once = parseLoadWords(words);
      EXPECT_FALSE(once == engine::LoadOptions{}) << "the option changed nothing";
      const Words again = optionsToWords(once);
      EXPECT_EQ(again, words);
      EXPECT_TRUE(parseLoadWords(again) == once);
      allLoad.insert(allLoad.end(), words.begin(), words.end());
    } else {
      const PictureOptions once = parsePictureWords(words);
      EXPECT_FALSE(once == PictureOptions{}) << "the option changed nothing";
      const Words again = optionsToWords(once);
      EXPECT_EQ(again, words);
      EXPECT_TRUE(parsePictureWords(again) == once);
      allPicture.insert(allPicture.end(), words.begin(), words.end());
    }
  }
  // All at once, in the table's order: the same words back.
  EXPECT_EQ(optionsToWords(parseLoadWords(allLoad)), allLoad);
  EXPECT_EQ(optionsToWords(parsePictureWords(allPicture)), allPicture);
}

TEST(SceneFiles, EveryOptionButTheDataFilesIsSavedAndTakenBack) {
  const auto table = nlohmann::json::parse(optionTableJson());
  const std::set<std::string> dataFiles{"anat",         "func",      "events",
                                        "opacity-from", "confounds", "mask"};
  Words loadWords, pictureWords;
  for (const auto& row : table) {
    if (dataFiles.count(row["name"].get<std::string>())) continue;
    const Words words = nonDefaultWords(row);
    Words& into = row["group"] == "load" ? loadWords : pictureWords;
    into.insert(into.end(), words.begin(), words.end());
  }
  engine::LoadOptions load = parseLoadWords(loadWords);
  const PictureOptions picture = parsePictureWords(pictureWords);
  FurnitureOptions furniture;
  furniture.colorbar = true, furniture.scaleBarMm = 20, furniture.dpi = 300;
  load.anatPath = "/data/sub-01/anat.nii.gz";  // data: not in the scene
  load.eventsPath = test::testSourceDir() + "/CMakeLists.txt";
  const std::string dir = test::scratchDir("scene");
  writeScene(dir + "/view.json", load, picture, furniture, {{"layout", "four"}});
  const auto scene = nlohmann::json::parse(std::ifstream(dir + "/view.json"));
  EXPECT_EQ(scene["boldray"], "scene");
  EXPECT_FALSE(scene["options"].contains("anat"));
  EXPECT_FALSE(scene["options"].contains("events"));
  EXPECT_EQ(scene["options"]["colorbar"], true);
  EXPECT_EQ(scene["options"]["clip"].size(), 2u);  // an option given again: a list
  EXPECT_EQ(scene["options"]["layout"], "four");
  // Taken back by a command that has every option: the same options, the data files aside.
  const Words all = sceneWords(dir + "/view.json", [](const std::string&) { return true; });
  Words loadAgain, pictureAgain;
  splitRenderWords(all, loadAgain, pictureAgain);
  engine::LoadOptions expected = load;
  expected.anatPath.clear(), expected.eventsPath.clear();
  EXPECT_TRUE(parseLoadWords(loadAgain) == expected);
  EXPECT_TRUE(parsePictureWords(pictureAgain) == picture);
  for (const char* word : {"--colorbar", "--scale-bar-mm", "--dpi", "--layout"})
    EXPECT_NE(std::find(all.begin(), all.end(), word), all.end()) << word;
  // A command without an option skips it; the command line's own options win.
  const Words some =
      sceneWords(dir + "/view.json", [](const std::string& name) { return name == "zoom"; });
  EXPECT_EQ(some, (Words{"--zoom", "0.75"}));
  const Words merged = withScene({"--scene", dir + "/view.json", "--zoom", "3"},
                                 [](const std::string& name) { return name != "scene"; });
  EXPECT_EQ(std::count(merged.begin(), merged.end(), "--zoom"), 1);
  EXPECT_EQ(*(std::find(merged.begin(), merged.end(), "--zoom") + 1), "3");
  EXPECT_EQ(withScene({"--zoom", "3"}, [](const std::string&) { return true; }),
            (Words{"--zoom", "3"}));
}

TEST(SceneFiles, ABadSceneNamesTheFileAndTheField) {
  const std::string dir = test::scratchDir("bad-scene");
  auto errorOf = [&](const std::string& text) {
    std::ofstream(dir + "/s.json") << text;
    try {
      sceneWords(dir + "/s.json", [](const std::string&) { return true; });
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto expectMentions = [](const std::string& message, const std::string& what) {
    EXPECT_NE(message.find("s.json"), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  expectMentions(errorOf("{\"boldray\": \"scene\", "), "JSON");
  expectMentions(errorOf(R"({"version": 1, "options": {}})"), "boldray");
  expectMentions(errorOf(R"({"boldray": "scene", "version": 7, "options": {}})"), "version");
  expectMentions(errorOf(R"({"boldray": "scene", "version": 1, "options": []})"), "options");
  expectMentions(errorOf(R"({"boldray": "scene", "version": 1, "options": {"zoom": {}}})"),
                 "options.zoom");
  EXPECT_EQ(errorOf(R"({"boldray": "scene", "version": 1, "options": {"zoom": 2}})"), "no error");
}

TEST(OptionSchema, NumbersAreWrittenSoTheyParseBackExactly) {
  PictureOptions o;
  o.view.view.azimuthDeg = 0.1 + 0.2;  // 0.30000000000000004
  o.appearance.threshold = 1.0 / 3.0;
  o.view.panMm = std::pair(-1e-7, 12345.678901234567);
  const PictureOptions back = parsePictureWords(optionsToWords(o));
  EXPECT_EQ(back.view.view.azimuthDeg, o.view.view.azimuthDeg);
  EXPECT_EQ(back.appearance.threshold, o.appearance.threshold);
  EXPECT_EQ(back.view.panMm, o.view.panMm);
}

TEST(OptionSchema, TheEngineViewAndTheShellsFormAreOneAnother) {
  const PictureOptions o =
      parsePictureWords({"--size", "64x48", "--pan", "3,-4", "--background", "0.25,0.5,1", "--clip",
                         "1,0,0,5", "--no-opacity-correction", "--azimuth", "30"});
  const engine::ViewOptions v = o.view.resolve();
  EXPECT_TRUE(CliViewOptions::from(v) == o.view);
  EXPECT_TRUE(CliViewOptions::from(v).resolve() == v);
}

TEST(OptionSchema, KeywordsBecomeWordsAndAnUnknownOneNamesTheKnown) {
  EXPECT_EQ(keywordsToWords({{"cluster_size", {"10"}}, {"cluster-run", {}}}, true, "load option"),
            (Words{"--cluster-size", "10", "--cluster-run"}));
  EXPECT_EQ(keywordsToWords({{"clip", {"1,0,0,0", "0,1,0,2"}}}, false, "option"),
            (Words{"--clip", "1,0,0,0", "--clip", "0,1,0,2"}));
  try {
    keywordsToWords({{"azimut", {"3"}}}, false, "option");
    ADD_FAILURE() << "took an unknown keyword";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown option 'azimut' (known: "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("azimuth"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace boldray::frontend
