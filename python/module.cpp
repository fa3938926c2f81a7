// boldray._boldray: the engine for Python (pybind11). The Pythonic layer — nibabel images, numpy
// arrays, keyword options, pictures that show themselves — is boldray/__init__.py; this file
// turns its words and buffers into engine calls, releasing the GIL while the engine works.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "boldray/boldray.h"
#include "boldray/engine/glm.h"
#include "boldray/engine/info.h"
#include "boldray/engine/live_run.h"
#include "boldray/engine/session.h"
#include "boldray/figure/study_figure.h"
#include "boldray/frontend/command_line.h"
#include "boldray/frontend/web_export.h"
#include "boldray/io/nifti_writer.h"

namespace py = pybind11;

namespace boldray::python {
namespace {

/// A source as __init__.py hands it over: a path, or (name, header bytes, voxel buffer).
std::shared_ptr<const io::NiftiMemoryImage> memoryImage(const py::tuple& t) {
  auto image = std::make_shared<io::NiftiMemoryImage>();
  image->name = t[0].cast<std::string>();
  const std::string header = t[1].cast<py::bytes>();
  image->header.assign(header.begin(), header.end());
  // The voxels stay in the array: a buffer view, kept alive by a reference to its object.
  const py::buffer buffer = t[2].cast<py::buffer>();
  const py::buffer_info info = buffer.request();
  image->voxels = {static_cast<const std::uint8_t*>(info.ptr),
                   static_cast<std::size_t>(info.size * info.itemsize)};
  auto* held = new py::object(t[2]);
  image->owner = std::shared_ptr<const void>(held, [](const void* p) {
    py::gil_scoped_acquire gil;  // released from engine threads too
    delete static_cast<const py::object*>(p);
  });
  return image;
}

/// A study and the render session its pictures are drawn through: one backend, its tables and
/// the scene of the last options, kept from one render to the next (a new backend only when
/// `renderer` names another, a new scene only when the appearance changes).
class PyStudy {
 public:
  PyStudy(const py::object& anat, const py::object& func, const std::vector<std::string>& words)
      : loadWords_(words) {
    engine::LoadOptions load = frontend::parseLoadWords(words);
    setSource(anat, load.anatPath, load.anatMemory);
    if (!func.is_none()) setSource(func, load.funcPath, load.funcMemory);
    py::gil_scoped_release release;
    study_ = engine::Study::load(load);
    session_ = std::make_unique<engine::RenderSession>(study_);
    load_ = load;
  }

  /// A live run (docs/live.md): the volumes appearing in `follow.dir`, over the anatomy the
  /// words name (--anat) or the folder's anat.nii.gz. Waits for nothing: next() takes them.
  PyStudy(const std::vector<std::string>& words, const engine::FollowOptions& follow)
      : loadWords_(words) {
    load_ = engine::withFollowedAnatomy(frontend::parseLoadWords(words), follow);
    py::gil_scoped_release release;
    live_ = std::make_unique<engine::LiveRun>(load_, follow);
    study_ = live_->study();
    session_ = std::make_unique<engine::RenderSession>(study_);
  }

  /// Waits for the live run's next volume and takes it in: false once the run has ended.
  bool next() {
    if (!live_) throw Error("next: the study is not a live run (boldray.follow)");
    py::gil_scoped_release release;
    const std::lock_guard lock(sessionMutex_);
    const std::size_t before = live_->volumes().size();
    while (live_->next())
      if (live_->volumes().size() > before) {
        session_->studyChanged();
        return true;
      }
    return false;
  }
  /// The volumes taken in: (path, translation mm, rotation rad, framewise displacement, flagged,
  /// read ms, realign ms, model ms, censored) each.
  py::list liveVolumes() const {
    py::list out;
    if (!live_) return out;
    for (const engine::LiveVolume& v : live_->volumes()) {
      const Vec3 &t = v.motion.translationMm, &r = v.motion.rotationRad;
      out.append(py::make_tuple(v.path, py::make_tuple(t.x, t.y, t.z),
                                py::make_tuple(r.x, r.y, r.z), v.framewiseDisplacementMm, v.flagged,
                                v.readMs, v.realignMs, v.modelMs, v.censored));
    }
    return out;
  }
  std::vector<std::string> liveWarnings() { return live_ ? live_->takeWarnings() : Warnings{}; }
  /// The live model's first contrast's z at the run's grid, (x, y, z) float32; None before it
  /// can be fitted.
  py::object liveZ() const {
    if (!live_ || !live_->result()) return py::none();
    const engine::GlmResult& r = *live_->result();
    const Volume z = r.volumeOf(r.contrasts.front().maps.z);
    const auto& d = z.grid.dims;
    py::array_t<float, py::array::f_style> out({d[0], d[1], d[2]});
    std::memcpy(out.mutable_data(), z.voxels.data(), z.voxels.size() * sizeof(float));
    return std::move(out);
  }

  /// The web page with this study inside, on the picture `words` ask for (`boldray export`).
  py::bytes exportPage(const std::vector<std::string>& words, const std::string& title) {
    const frontend::PictureOptions o = frontend::parsePictureWords(words);  // bad words fail here
    std::string page;
    {
      py::gil_scoped_release release;
      {
        const std::lock_guard lock(sessionMutex_);  // the picture the page opens on must draw
        session_->set(o.appearance, o.view.resolve(), o.shot.mode, o.shot.time);
      }
      const auto input = [](const std::string& path,
                            const std::shared_ptr<const io::NiftiMemoryImage>& memory,
                            const char* name) {
        return memory ? frontend::webInputFromMemory(name, memory->header, memory->voxels)
                      : frontend::webInputFromFile(path);
      };
      frontend::WebExport e;
      e.anatomy = input(load_.anatPath, load_.anatMemory, "anat.nii.gz");
      if (!load_.funcPath.empty())
        e.functional.push_back(input(load_.funcPath, load_.funcMemory, "func.nii.gz"));
      e.loadWords = loadWords_;
      frontend::addLoadInputs(load_, e);
      e.pictureWords = words;
      e.title = title;
      page = frontend::exportedPage(frontend::webSiteFolder(), e);
    }
    return py::bytes(page);
  }

  std::int64_t timePoints() const { return study_->timePoints(); }
  std::vector<double> affine() const {
    std::vector<double> m;
    if (!study_->hasFunctional()) return m;
    for (const auto& row : study_->data().functional->grid().worldFromVoxel.m)
      m.insert(m.end(), row.begin(), row.end());
    return m;
  }
  double tr() const { return study_->repetitionTimeSeconds(); }
  double threshold() const { return study_->activityScale().threshold; }
  const Warnings& warnings() const { return study_->warnings(); }
  bool statisticalMap() const { return study_->isStatisticalMap(); }
  std::int64_t heldBytes() const {
    return study_->hasFunctional() ? study_->data().functional->heldBytes() : 0;
  }

  /// RGBA8 of the picture `words` ask for, (height, width, 4).
  py::array_t<std::uint8_t> render(const std::vector<std::string>& words) {
    const frontend::PictureOptions o = frontend::parsePictureWords(words);
    const engine::ViewOptions view = o.view.resolve();
    Frame frame;
    {
      py::gil_scoped_release release;
      const std::lock_guard lock(sessionMutex_);  // Python threads may share a study
      session_->set(o.appearance, view, o.shot.mode, o.shot.time);
      session_->render(frame);
    }
    const io::Rgb8Image rgb = toRgb8(frame);
    py::array_t<std::uint8_t> out({frame.height, frame.width, 4});
    std::uint8_t* p = out.mutable_data();
    for (std::size_t i = 0; i < static_cast<std::size_t>(frame.width) * frame.height; ++i) {
      std::memcpy(p + 4 * i, &rgb.rgb[3 * i], 3);
      const float a = std::clamp(frame.rgba[4 * i + 3], 0.0f, 1.0f);
      p[4 * i + 3] = static_cast<std::uint8_t>(std::lround(a * 255.0f));
    }
    return out;
  }

  /// The picture `words` ask for with its furniture, or (a layout given) a figure of several
  /// views, written to `path` (PNG, SVG, PDF): `boldray render` and `boldray figure`.
  void figure(const std::string& path, const std::vector<std::string>& words,
              const figure::FigureRequest& request, bool several) {
    const frontend::PictureOptions o = frontend::parsePictureWords(words);
    const engine::ViewOptions view = o.view.resolve();
    if (several) figure::parseFigureLayout(request.layout, 0);  // a bad layout fails first
    py::gil_scoped_release release;
    const std::lock_guard lock(sessionMutex_);
    if (several) {
      figure::writeFigure(path, *session_, o.appearance, view, o.shot.mode, o.shot.time, request);
    } else {
      session_->set(o.appearance, view, o.shot.mode, o.shot.time);
      figure::writePicture(path, *session_, request, o.appearance);
    }
  }

  /// A scene file of this study's load options and the picture `words` ask for (`--save-scene`).
  void saveScene(const std::string& path, const std::vector<std::string>& words,
                 const std::vector<std::pair<std::string, std::string>>& more) {
    frontend::writeScene(path, load_, frontend::parsePictureWords(words), {}, more);
  }

  void movie(const std::string& path, bool turntable, int frames, int framesPerVolume, double fps,
             const std::vector<std::string>& words) {
    const frontend::PictureOptions o = frontend::parsePictureWords(words);
    const engine::ViewOptions view = o.view.resolve();
    engine::MovieSpec spec;
    spec.turntable = turntable;
    spec.frames = frames;
    spec.framesPerVolume = framesPerVolume;
    spec.fps = fps > 0 ? fps : (turntable ? 24.0 : 10.0);
    py::gil_scoped_release release;
    const std::lock_guard lock(sessionMutex_);
    session_->set(o.appearance, view, o.shot.mode, o.shot.time);
    session_->writeMovie(spec, path, [](int, int) {});
  }

  /// The cluster table of the picture `words` describe (`boldray clusters --json`), with atlas
  /// labels from `atlas` (a name or a label image) when given.
  std::string clusters(const std::vector<std::string>& words, const std::string& atlas,
                       const std::string& atlasLabels) {
    const frontend::PictureOptions o = frontend::parsePictureWords(words);
    std::optional<LabelAtlas> labels;
    Warnings warnings;
    if (!atlas.empty()) labels = engine::loadAtlas(atlas, atlasLabels, warnings);
    py::gil_scoped_release release;
    const auto resources = study_->makeScene(o.appearance, 0);
    const double time = o.shot.time ? *o.shot.time : study_->defaultTime(*resources);
    return engine::clusterTableJson(
        engine::clusterTable(*study_, *resources, time, labels ? &*labels : nullptr));
  }

  /// Activity of time point `t` on the run's grid, (x, y, z) float32.
  py::array_t<float> activity(std::int64_t t) const {
    if (!study_->hasFunctional()) throw Error("activity: the study has no functional run");
    if (t < 0 || t >= study_->timePoints())
      throw Error("activity: time point " + std::to_string(t) + " is outside 0.." +
                  std::to_string(study_->timePoints() - 1));
    const auto& d = study_->data().functional->grid().dims;
    py::array_t<float, py::array::f_style> out({d[0], d[1], d[2]});
    float* p = out.mutable_data();
    const std::int64_t n = d[0] * d[1] * d[2];
    py::gil_scoped_release release;
    const engine::ActivityReader activity = study_->activityReader(t);
    for (std::int64_t i = 0; i < n; ++i) p[i] = static_cast<float>(activity(i));
    return out;
  }

  /// The signal at the functional voxel nearest to a world point: (values, baseline, is
  /// activity, voxel index, a model's fit); empty values outside the run.
  py::tuple timeCourse(double x, double y, double z) const {
    const engine::TimeCourse c = study_->timeCourse({x, y, z});
    return py::make_tuple(py::array_t<float>(c.values.size(), c.values.data()), c.baseline,
                          c.isActivity, c.functionalIndex,
                          py::array_t<float>(c.fitted.size(), c.fitted.data()));
  }

 private:
  static void setSource(const py::object& source, std::string& path,
                        std::shared_ptr<const io::NiftiMemoryImage>& memory) {
    if (py::isinstance<py::str>(source)) {
      path = source.cast<std::string>();
      return;
    }
    memory = memoryImage(source.cast<py::tuple>());
    path = memory->name;
  }

  std::unique_ptr<engine::LiveRun> live_;  ///< boldray.follow's; declared first, goes last
  std::shared_ptr<engine::Study> study_;
  std::mutex sessionMutex_;
  std::unique_ptr<engine::RenderSession> session_;  ///< guarded by sessionMutex_
  engine::LoadOptions load_;                        ///< the sources, for an exported page
  std::vector<std::string> loadWords_;
};

/// A NIfTI-1 header (348 bytes + the 4 extension bytes) for an array of `shape` and datatype
/// `code` placed by `affine` (4×4, row-major): sform code 2 ("aligned"), as nibabel writes an
/// image made from an array and an affine.
py::bytes arrayHeader(const std::vector<std::int64_t>& shape, int code, bool bigEndian,
                      const std::vector<double>& affine) {
  if (shape.size() < 3 || shape.size() > 4)
    throw Error("the array has " + std::to_string(shape.size()) +
                " dimensions; a volume has 3 (x, y, z), a run 4 (x, y, z, t)");
  if (affine.size() != 16) throw Error("the affine must be 4x4");
  io::NiftiWriteSpec spec;
  spec.dims = shape;
  spec.datatype = static_cast<io::DataType>(code);
  spec.bigEndian = bigEndian;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const double v = affine[static_cast<std::size_t>(4 * r + c)];
      if (!std::isfinite(v)) throw Error("the affine holds a non-finite value");
      spec.worldFromVoxel.m[r][c] = v;
    }
  spec.qformCode = 0;
  spec.sformCode = 2;
  const std::vector<std::uint8_t> bytes = io::encodeNifti(spec, {});
  return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

/// A map of `grid` as an (x, y, z) float32 array.
py::array_t<float> gridArray(const Grid& grid, const std::vector<float>& values) {
  const auto& d = grid.dims;
  py::array_t<float, py::array::f_style> out({d[0], d[1], d[2]});
  std::memcpy(out.mutable_data(), values.data(), values.size() * sizeof(float));
  return out;
}

/// `boldray glm` on the run at `func` with the load words' events or blocks, TR, model options
/// and cluster extent: (the contrasts as [(label, expression, {stat: array})], the affine
/// (4×4, row-major), the design's names and columns, warnings).
py::tuple fitGlm(const std::string& func, const std::vector<std::string>& words) {
  engine::LoadOptions load = frontend::parseLoadWords(words);
  load.funcPath = func;
  const engine::GlmOptions o = engine::glmOptionsOf(load);
  const model::HeightThreshold height = engine::heightThreshold(o.model);
  engine::GlmResult r;
  std::vector<std::vector<float>> thresholded;
  {
    py::gil_scoped_release release;
    r = engine::fitGlm(o);
    for (const engine::GlmContrast& c : r.contrasts)
      thresholded.push_back(engine::thresholdedZ(r, c, height, o.clusters));
  }
  py::list contrasts;
  for (std::size_t i = 0; i < r.contrasts.size(); ++i) {
    const engine::GlmContrast& c = r.contrasts[i];
    py::dict maps;
    for (const auto& [stat, values] : engine::statMaps(c.maps))
      maps[stat.c_str()] = gridArray(r.grid, r.volumeOf(*values).voxels);
    maps["z_thresholded"] = gridArray(r.grid, r.volumeOf(thresholded[i]).voxels);
    contrasts.append(py::make_tuple(c.label, c.expression, maps));
  }
  std::vector<double> affine;
  for (const auto& row : r.grid.worldFromVoxel.m)
    affine.insert(affine.end(), row.begin(), row.end());
  return py::make_tuple(contrasts, affine, r.design.names, r.design.columns, r.warnings);
}

}  // namespace
}  // namespace boldray::python

PYBIND11_MODULE(_boldray, m) {
  using namespace boldray;
  using python::PyStudy;
  m.doc() = "boldray's engine (see the boldray package for the Python API)";
  py::register_exception<Error>(m, "Error", PyExc_ValueError);
  m.def("version", [] { return std::string(version()); });
  m.def("info_json", &engine::describeFileJson, py::arg("path"),
        py::call_guard<py::gil_scoped_release>());
  m.def("array_header", &python::arrayHeader);
  m.def("renderer_names", &engine::rendererNames);
  m.def("glm", &python::fitGlm, py::arg("func"), py::arg("words"));
  m.def("option_table", &frontend::optionTableJson);
  // `words` with the options of scene file `path` of the load (or the picture) group first, but
  // those `words` give themselves.
  m.def("with_scene", [](const std::string& path, std::vector<std::string> words, bool load) {
    const std::vector<std::string> names =
        load ? frontend::loadOptionNames() : frontend::pictureOptionNames();
    const std::set<std::string> known(names.begin(), names.end());
    words.insert(words.begin(), {"--scene", path});
    std::vector<std::string> merged = frontend::withScene(
        words, [&](const std::string& name) { return name != "scene" && known.count(name) > 0; });
    const auto scene = std::find(merged.begin(), merged.end(), "--scene");
    merged.erase(scene, scene + 2);
    return merged;
  });
  py::class_<figure::FigureRequest>(m, "FigureRequest")
      .def(py::init<>())
      .def_readwrite("layout", &figure::FigureRequest::layout)
      .def_readwrite("title", &figure::FigureRequest::title)
      .def_readwrite("caption", &figure::FigureRequest::caption)
      .def_readwrite("colorbar", &figure::FigureRequest::colorbar)
      .def_readwrite("orientation_labels", &figure::FigureRequest::orientationLabels)
      .def_readwrite("scale_bar_mm", &figure::FigureRequest::scaleBarMm)
      .def_readwrite("dpi", &figure::FigureRequest::dpi);
  m.def("keyword_words",
        [](const std::vector<std::pair<std::string, std::vector<std::string>>>& keywords, bool load,
           const std::string& what) {
          std::vector<frontend::Keyword> k;
          for (const auto& [name, values] : keywords) k.push_back({name, values});
          return frontend::keywordsToWords(k, load, what);
        });
  py::class_<PyStudy>(m, "Study")
      .def(py::init<const py::object&, const py::object&, const std::vector<std::string>&>())
      .def_property_readonly("n_time_points", &PyStudy::timePoints)
      .def_property_readonly("tr", &PyStudy::tr)
      .def_property_readonly("threshold", &PyStudy::threshold)
      .def_property_readonly("warnings", &PyStudy::warnings)
      .def_property_readonly("is_statistical_map", &PyStudy::statisticalMap)
      .def_property_readonly("held_bytes", &PyStudy::heldBytes)
      .def("render", &PyStudy::render)
      .def("export_page", &PyStudy::exportPage)
      .def("movie", &PyStudy::movie)
      .def("figure", &PyStudy::figure)
      .def("save_scene", &PyStudy::saveScene)
      .def("activity", &PyStudy::activity)
      .def("clusters", &PyStudy::clusters)
      .def("time_course", &PyStudy::timeCourse)
      .def(py::init([](const std::vector<std::string>& words, const std::string& dir,
                       double timeout, int realignTo, double fdLimit, bool motionConfounds,
                       int arEvery, bool censor) {
        engine::FollowOptions follow;
        follow.dir = dir;
        follow.timeoutSeconds = timeout;
        follow.realignTo = realignTo;
        follow.fdLimitMm = fdLimit;
        follow.motionConfounds = motionConfounds;
        follow.arEvery = arEvery;
        follow.censor = censor;
        return std::make_unique<PyStudy>(words, follow);
      }))
      .def("next", &PyStudy::next)
      .def_property_readonly("live_volumes", &PyStudy::liveVolumes)
      .def("live_warnings", &PyStudy::liveWarnings)
      .def("live_z", &PyStudy::liveZ)
      .def_property_readonly("run_affine", &PyStudy::affine);
}
