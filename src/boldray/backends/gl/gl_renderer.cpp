#include "boldray/backends/gl/gl_renderer.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>
#include <unordered_map>
#include <vector>

#include "boldray/backends/gl/gl_api.h"
#include "boldray/backends/gl/gl_program.h"
#include "boldray/backends/gl/gl_textures.h"
#include "boldray/util/error.h"

namespace boldray::gl {

/// Texture units of the shader's samplers.
enum Unit : int {
  kAnatomyUnit,
  kAnatomyColourUnit,
  kOpacityUnit,
  kColormapsUnit,
  kAnatomyCellsUnit,
  kActivityUnit,
  kBaselineUnit,
  kActivityCellsUnit,
  kNextActivityUnit,
  kNextActivityCellsUnit,
  kOpacityMapUnit,
  kOverlaysUnit,
  kOverlayColoursUnit
};

struct GlRenderer::State {
  std::optional<Program> floatProgram, integerProgram;
  VertexArray vertexArray;
  Framebuffer framebuffer;
  Texture target;
  int targetWidth = 0, targetHeight = 0;
  std::vector<float> readback;

  const Volume* anatomySource = nullptr;
  const MacrocellGrid* anatomyCellsSource = nullptr;
  VolumeTexture anatomy, anatomyColour, anatomyCells;
  Texture opacity, colormaps;
  const Volume* baselineSource = nullptr;
  VolumeTexture baseline;
  const Volume* opacityMapSource = nullptr;  // dual coding's map
  VolumeTexture opacityMap;
  // The overlay layers' volumes, stacked along z, and their colours (two rows a layer).
  std::vector<const Volume*> overlaySources;
  VolumeTexture overlays;
  std::vector<int> overlaySlices;
  Texture overlayColours;

  /// Time points kept by their scene's residentKey, least recently used first out.
  struct Resident {
    VolumeTexture activity, cells;
    std::uint64_t lastUse = 0;
  };
  std::unordered_map<std::uint64_t, Resident> resident;
  std::int64_t residentBytes = 0;
  std::uint64_t clock = 0;
  VolumeTexture streamed, streamedCells;  // a time point with no key
  const VolumeTexture* activity = nullptr;
  const VolumeTexture* activityCells = nullptr;
  // Blending two resident time points (a fractional time): the later one and its weight.
  const VolumeTexture* nextActivity = nullptr;
  const VolumeTexture* nextActivityCells = nullptr;
  float blendWeight = 0;

  /// The resident textures of `key` (uploading `volume` and `cells` when new), or null when
  /// they do not fit the budget. Evicts the least recently used others to make room.
  Resident* keep(std::uint64_t key, const Volume& volume, const MacrocellGrid* cells,
                 std::int64_t budget, std::int64_t& uploaded) {
    if (const auto found = resident.find(key); found != resident.end()) {
      found->second.lastUse = ++clock;
      return &found->second;
    }
    const std::int64_t bytes = volume.grid.voxelCount() * 4 + (cells ? cells->cellCount() * 8 : 0);
    if (bytes > budget) return nullptr;
    while (!resident.empty() && residentBytes + bytes > budget) {
      auto oldest = std::min_element(
          resident.begin(), resident.end(),
          [](const auto& x, const auto& y) { return x.second.lastUse < y.second.lastUse; });
      residentBytes -= oldest->second.activity.bytes + oldest->second.cells.bytes;
      resident.erase(oldest);
    }
    Resident& kept = resident[key];
    uploadFloatVolume(volume, kept.activity, "a time point");
    if (cells) kept.cells = uploadCells(*cells, "a time point's cells");
    residentBytes += kept.activity.bytes + kept.cells.bytes;
    uploaded += kept.activity.bytes + kept.cells.bytes;
    kept.lastUse = ++clock;
    return &kept;
  }

  Program& program(bool integerAnatomy) {
    std::optional<Program>& p = integerAnatomy ? integerProgram : floatProgram;
    if (!p)
      p.emplace(integerAnatomy ? std::vector<std::string>{"ANATOMY_INTEGER"}
                               : std::vector<std::string>{});
    return *p;
  }
};

namespace {

void bindTexture(int unit, GLenum kind, GLuint texture) {
  glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(unit));
  glBindTexture(kind, texture);
}

/// Column-major floats of a row-major Mat4 (GLSL's layout).
std::array<float, 16> columnMajor(const Mat4& m) {
  std::array<float, 16> out{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[static_cast<std::size_t>(c * 4 + r)] = float(m.m[r][c]);
  return out;
}

/// The shader's stand-in for +infinity (a hidden sign's threshold): WebGL2 need not keep ±inf
/// in uniforms, and no activity reaches 3e38.
float finiteThreshold(double threshold) {
  return float(std::min(threshold, 3.0e38));
}

void setVec3(GLint location, Vec3 v) {
  glUniform3f(location, float(v.x), float(v.y), float(v.z));
}

void setDims(GLint location, const std::array<int, 3>& d) {
  glUniform3i(location, d[0], d[1], d[2]);
}

std::array<int, 3> cellCounts(const MacrocellGrid& cells) {
  return {int(cells.cells[0]), int(cells.cells[1]), int(cells.cells[2])};
}

}  // namespace

std::unique_ptr<GlRenderer> GlRenderer::makeHeadless() {
  return std::unique_ptr<GlRenderer>(new GlRenderer(HeadlessContext::make()));
}

std::unique_ptr<GlRenderer> GlRenderer::inCurrentContext() {
  return std::unique_ptr<GlRenderer>(new GlRenderer(nullptr));
}

GlRenderer::GlRenderer(std::unique_ptr<HeadlessContext> context) : context_(std::move(context)) {
  const ContextScope scope(context_.get());
  info_ = currentGlInfo();
  state_ = std::make_unique<State>();
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  state_->vertexArray = VertexArray(id);
  state_->program(false);  // compile now: a driver that rejects the shader fails here, clearly
}

GlRenderer::~GlRenderer() {
  // GL objects die with their context current.
  const ContextScope scope(context_.get());
  state_.reset();
}

void GlRenderer::setScene(const Scene& scene, SceneChange changes) {
  scene_ = scene;
  pending_ = pending_ | changes;
}

std::int64_t GlRenderer::textureBytes() const {
  const State& s = *state_;
  return s.anatomy.bytes + s.anatomyColour.bytes + s.anatomyCells.bytes + s.baseline.bytes +
         s.opacityMap.bytes + s.overlays.bytes + s.residentBytes + s.streamed.bytes +
         s.streamedCells.bytes + (OpacityTable::kEntries + Colormap::kEntries * 3 * 4) * 4;
}

void GlRenderer::prepare() {
  const auto start = std::chrono::steady_clock::now();
  State& s = *state_;
  lastUpload_ = 0;
  const bool data = any(pending_, SceneChange::Data);
  if (data) {
    s.resident.clear();
    s.residentBytes = 0;
  }
  const StructuralLayer& a = scene_.anatomy;
  if (data || a.volume != s.anatomySource) {
    s.anatomy = {};
    s.anatomyColour = {};
    if (a.volume) {
      s.anatomy = uploadAnatomy(*a.volume, "the anatomy");
      lastUpload_ += s.anatomy.bytes;
      if (a.hasColour()) s.anatomyColour = uploadColour(a.colourChannels, "the anatomy's colour");
    }
    s.anatomySource = a.volume;
  }
  if (data || a.cells != s.anatomyCellsSource) {
    s.anatomyCells = a.cells ? uploadCells(*a.cells, "the anatomy's macrocells") : VolumeTexture{};
    s.anatomyCellsSource = a.cells;
  }
  if (any(pending_, SceneChange::Appearance | SceneChange::Data) || !s.colormaps) {
    if (a.opacity) s.opacity = uploadOpacityTable(*a.opacity);
    const FunctionalLayer& f = scene_.functional;
    s.colormaps = uploadColormaps(
        {a.colormap, f.colormap, f.negativeColormap ? f.negativeColormap : f.colormap});
  }
  const FunctionalLayer& f = scene_.functional;
  if (f.baseline && !f.difference && (data || f.baseline != s.baselineSource)) {
    uploadFloatVolume(*f.baseline, s.baseline, "the baseline");
    s.baselineSource = f.baseline;
    lastUpload_ += s.baseline.bytes;
  }
  if (data || f.opacityMap != s.opacityMapSource) {
    s.opacityMap = {};
    if (f.opacityMap) {
      uploadFloatVolume(*f.opacityMap, s.opacityMap, "the opacity map");
      lastUpload_ += s.opacityMap.bytes;
    }
    s.opacityMapSource = f.opacityMap;
  }
  prepareOverlays();
  if (any(pending_, SceneChange::TimePoint | SceneChange::Data)) selectTimePoint();
  pending_ = SceneChange::None;
  lastPrepareMs_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void GlRenderer::prepareOverlays() {
  State& s = *state_;
  std::vector<const Volume*> sources;
  bool labels = false;
  for (const OverlayLayer& o : scene_.overlays) {
    sources.push_back(o.volume());
    labels = labels || o.labels;
  }
  // A map's volume is the study's, kept as long as it is; a label image's shown indices are
  // made per scene, and a new scene's may sit where the last one's did: again at each.
  const bool newScene = any(pending_, SceneChange::Appearance | SceneChange::Data);
  if (sources != s.overlaySources || any(pending_, SceneChange::Data) || (labels && newScene)) {
    s.overlays = sources.empty() ? VolumeTexture{}
                                 : uploadStacked(sources, s.overlaySlices, "the overlay layers");
    lastUpload_ += s.overlays.bytes;
    s.overlaySources = sources;
  }
  if (!newScene && s.overlayColours) return;
  // Rows 2i and 2i + 1: a map's colour maps (+, −), or a label image's colours by index.
  std::vector<std::vector<Rgb>> rows;
  for (const OverlayLayer& o : scene_.overlays) {
    if (o.labels) {
      rows.push_back(*o.labelColours);
      rows.emplace_back();
      continue;
    }
    for (const Colormap* map : {o.map.colormap, o.map.negativeColormap}) {
      const Colormap* shown = map ? map : o.map.colormap;
      rows.emplace_back(shown->table().begin(), shown->table().end());
    }
  }
  s.overlayColours = uploadColourRows(rows, "the overlay layers' colours");
}

void GlRenderer::setOverlayUniforms(Program& program) {
  const State& s = *state_;
  const auto u = [&](const char* name) { return program.uniform(name); };
  const int count = static_cast<int>(scene_.overlays.size());
  glUniform1i(u("uOverlayCount"), count);
  if (count == 0) return;
  std::vector<float> voxelFromWorld, rules, look;
  std::vector<int> boxes;
  for (int i = 0; i < count; ++i) {
    const OverlayLayer& o = scene_.overlays[static_cast<std::size_t>(i)];
    const Grid& g = o.volume()->grid;
    const std::array<float, 16> m = columnMajor(g.voxelFromWorld);
    voxelFromWorld.insert(voxelFromWorld.end(), m.begin(), m.end());
    boxes.insert(boxes.end(), {int(g.dims[0]), int(g.dims[1]), int(g.dims[2]),
                               s.overlaySlices[static_cast<std::size_t>(i)]});
    const FunctionalLayer& f = o.map;
    rules.insert(rules.end(), {finiteThreshold(f.threshold), finiteThreshold(f.negativeThreshold),
                               float(f.thresholdFloor), float(f.maxMagnitude)});
    look.insert(look.end(),
                {float(o.labels ? o.labelOpacity : f.opacityScale), o.labels ? 1.0f : 0.0f,
                 float(static_cast<int>(o.blend)), f.negativeColormap ? 1.0f : 0.0f});
  }
  glUniformMatrix4fv(u("uOverlayVoxelFromWorld"), count, GL_FALSE, voxelFromWorld.data());
  glUniform4iv(u("uOverlayBox"), count, boxes.data());
  glUniform4fv(u("uOverlayRules"), count, rules.data());
  glUniform4fv(u("uOverlayLook"), count, look.data());
  bindTexture(kOverlaysUnit, GL_TEXTURE_3D, s.overlays.texture.get());
  bindTexture(kOverlayColoursUnit, GL_TEXTURE_2D, s.overlayColours.get());
}

void GlRenderer::selectTimePoint() {
  State& s = *state_;
  const FunctionalLayer& f = scene_.functional;
  s.activity = s.activityCells = s.nextActivity = s.nextActivityCells = nullptr;
  s.blendWeight = 0;
  const Volume* v = f.difference ? f.difference : f.current;
  if (!v || (!f.difference && !f.baseline)) return;
  // Between two time points: both resident, blended per sample (nothing streamed).
  if (f.blendWeight > 0 && f.blend[0].volume && f.blend[1].volume) {
    State::Resident* a = s.keep(f.blend[0].residentKey, *f.blend[0].volume, f.blend[0].cells,
                                residentBudget_, lastUpload_);
    State::Resident* b = s.keep(f.blend[1].residentKey, *f.blend[1].volume, f.blend[1].cells,
                                residentBudget_, lastUpload_);
    if (a && b && s.resident.count(f.blend[0].residentKey)) {  // b's upload may have evicted a
      s.activity = &a->activity;
      s.nextActivity = &b->activity;
      const bool cells = a->cells.texture && b->cells.texture;
      s.activityCells = cells ? &a->cells : nullptr;
      s.nextActivityCells = cells ? &b->cells : nullptr;
      s.blendWeight = float(f.blendWeight);
      return;
    }
  }
  State::Resident* kept =
      f.residentKey != 0 ? s.keep(f.residentKey, *v, f.activityCells, residentBudget_, lastUpload_)
                         : nullptr;
  if (kept) {
    s.activity = &kept->activity;
    s.activityCells = kept->cells.texture ? &kept->cells : nullptr;
    return;
  }
  // Streamed: uploaded for this time point only.
  uploadFloatVolume(*v, s.streamed, "a time point");
  s.streamedCells =
      f.activityCells ? uploadCells(*f.activityCells, "a time point's cells") : VolumeTexture{};
  lastUpload_ += s.streamed.bytes + s.streamedCells.bytes;
  s.activity = &s.streamed;
  s.activityCells = f.activityCells ? &s.streamedCells : nullptr;
}

void GlRenderer::draw(const OrbitCamera& camera, const RenderParams& params, int width,
                      int height) {
  State& s = *state_;
  if (params.clipPlanes.size() > 3)
    throw Error("--clip: the GPU renderer takes at most 3 clip planes (" +
                std::to_string(params.clipPlanes.size()) + " given)");
  const StructuralLayer& a = scene_.anatomy;
  const bool hasAnatomy = a.volume && a.opacity && a.colormap;
  Program& program = s.program(hasAnatomy && s.anatomy.integer);
  glUseProgram(program.id());
  glBindVertexArray(s.vertexArray.get());
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_CULL_FACE);
  glViewport(0, 0, width, height);
  setRayUniforms(program, camera, params, width, height);
  glUniform1i(program.uniform("uHasAnatomy"), hasAnatomy);
  if (hasAnatomy) setAnatomyUniforms(program);
  bindTexture(kColormapsUnit, GL_TEXTURE_2D, s.colormaps.get());
  const FunctionalLayer& f = scene_.functional;
  const bool hasFunctional = f.current && s.activity && f.colormap && (f.difference || f.baseline);
  glUniform1i(program.uniform("uHasFunctional"), hasFunctional);
  if (hasFunctional) setFunctionalUniforms(program);
  setOverlayUniforms(program);
  for (const auto& [name, unit] : {std::pair{"uAnatomy", kAnatomyUnit},
                                   {"uAnatomyColour", kAnatomyColourUnit},
                                   {"uOpacityTable", kOpacityUnit},
                                   {"uColormaps", kColormapsUnit},
                                   {"uAnatomyCells", kAnatomyCellsUnit},
                                   {"uActivity", kActivityUnit},
                                   {"uBaseline", kBaselineUnit},
                                   {"uActivityCells", kActivityCellsUnit},
                                   {"uNextActivity", kNextActivityUnit},
                                   {"uNextActivityCells", kNextActivityCellsUnit},
                                   {"uOpacityMap", kOpacityMapUnit},
                                   {"uOverlays", kOverlaysUnit},
                                   {"uOverlayColours", kOverlayColoursUnit}})
    glUniform1i(program.uniform(name), unit);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glActiveTexture(GL_TEXTURE0);
  checkGlError("the ray-casting draw");
}

void GlRenderer::setRayUniforms(Program& program, const OrbitCamera& camera,
                                const RenderParams& params, int width, int height) {
  const auto u = [&](const char* name) { return program.uniform(name); };
  const CameraFrame view = cameraFrame(camera, width, height);
  setVec3(u("uEyeWorld"), view.eyeWorld);
  setVec3(u("uForwardWorld"), view.forwardWorld);
  setVec3(u("uRightWorld"), view.rightWorld);
  setVec3(u("uUpWorld"), view.upWorld);
  glUniform2f(u("uTanHalfFov"), float(view.tanHalfFovY * view.aspect), float(view.tanHalfFovY));
  glUniform2f(u("uViewportSize"), float(width), float(height));
  glUniform1i(u("uMode"), static_cast<int>(params.mode));
  const Volume* spacingSource =
      scene_.anatomy.volume ? scene_.anatomy.volume : scene_.functional.current;
  const double stepMm =
      params.stepVoxels * (spacingSource ? spacingSource->grid.minSpacingMm() : 1);
  glUniform1f(u("uStepMm"), float(stepMm));
  glUniform1f(u("uStepRatio"), float(params.opacityCorrection ? params.stepVoxels : 1.0));
  glUniform1f(u("uTerminateAt"), float(params.terminateAt));
  glUniform3f(u("uBackground"), params.background.r, params.background.g, params.background.b);
  std::array<float, 12> planes{};
  for (std::size_t i = 0; i < params.clipPlanes.size(); ++i) {
    const ClipPlane& p = params.clipPlanes[i];
    planes[4 * i] = float(p.normalWorld.x);
    planes[4 * i + 1] = float(p.normalWorld.y);
    planes[4 * i + 2] = float(p.normalWorld.z);
    planes[4 * i + 3] = float(p.offsetMm);
  }
  glUniform1i(u("uClipCount"), static_cast<int>(params.clipPlanes.size()));
  glUniform4fv(u("uClipPlanes"), 3, planes.data());
  glUniform1i(u("uCutaway"), params.cutaway);
  glUniform1f(u("uShowThroughMm"), float(scene_.showThroughMm));
  glUniform2f(u("uVeil"), float(ShowThrough::kNearVeil), float(ShowThrough::kFarVeil));
}

void GlRenderer::setAnatomyUniforms(Program& program) {
  const State& s = *state_;
  const StructuralLayer& a = scene_.anatomy;
  const auto u = [&](const char* name) { return program.uniform(name); };
  const Grid& g = a.volume->grid;
  glUniformMatrix4fv(u("uAnatomyVoxelFromWorld"), 1, GL_FALSE,
                     columnMajor(g.voxelFromWorld).data());
  setDims(u("uAnatomyDims"), s.anatomy.dims);
  glUniform1f(u("uAnatomyOffset"), s.anatomy.offset);
  glUniform2f(u("uWindow"), float(a.window.min), float(a.window.max));
  glUniform1f(u("uAnatomyOpacity"), float(a.opacityScale));
  glUniform1i(u("uAnatomyRgb"), a.hasColour() && s.anatomyColour.texture);
  glUniform1i(u("uShading"), a.shading);
  glUniform1f(u("uFlatEpsilon"), float(Shading::flatEpsilon(a.window, g.minSpacingMm())));
  glUniform4f(u("uShadingTerms"), float(Shading::kAmbient), float(Shading::kDiffuse),
              float(Shading::kSpecular), float(Shading::kShininess));
  const bool skip = skipping_ && s.anatomyCells.texture;
  glUniform1i(u("uAnatomySkip"), skip);
  if (skip) {
    setDims(u("uAnatomyCellCount"), cellCounts(*a.cells));
    glUniform1f(u("uAnatomyCellVoxels"), float(a.cells->cellVoxels));
  }
  bindTexture(kAnatomyUnit, GL_TEXTURE_3D, s.anatomy.texture.get());
  bindTexture(kAnatomyColourUnit, GL_TEXTURE_3D, s.anatomyColour.texture.get());
  bindTexture(kOpacityUnit, GL_TEXTURE_2D, s.opacity.get());
  bindTexture(kAnatomyCellsUnit, GL_TEXTURE_3D, s.anatomyCells.texture.get());
}

void GlRenderer::setFunctionalUniforms(Program& program) {
  const State& s = *state_;
  const FunctionalLayer& f = scene_.functional;
  const auto u = [&](const char* name) { return program.uniform(name); };
  glUniformMatrix4fv(u("uFunctionalVoxelFromWorld"), 1, GL_FALSE,
                     columnMajor(f.current->grid.voxelFromWorld).data());
  setDims(u("uFunctionalDims"), s.activity->dims);
  glUniform1i(u("uHasDifference"), f.difference != nullptr);
  glUniform2f(u("uThresholds"), finiteThreshold(f.threshold), finiteThreshold(f.negativeThreshold));
  glUniform1i(u("uSignedMaps"), f.negativeColormap != nullptr);
  glUniform1f(u("uThresholdFloor"), float(f.thresholdFloor));
  const bool dual = f.opacityMap && s.opacityMap.texture;
  glUniform1i(u("uHasOpacityMap"), dual);
  if (dual) {
    glUniformMatrix4fv(u("uOpacityMapVoxelFromWorld"), 1, GL_FALSE,
                       columnMajor(f.opacityMap->grid.voxelFromWorld).data());
    setDims(u("uOpacityMapDims"), s.opacityMap.dims);
    glUniform2f(u("uOpacityRange"), float(f.opacityLow), float(f.opacityHigh));
  }
  bindTexture(kOpacityMapUnit, GL_TEXTURE_3D, dual ? s.opacityMap.texture.get() : 0);
  glUniform1f(u("uMaxMagnitude"), float(f.maxMagnitude));
  glUniform1f(u("uFunctionalOpacity"), float(f.opacityScale));
  glUniform1i(u("uMaximumProjection"), f.projection == Projection::Maximum);
  const bool blending = s.nextActivity != nullptr;
  glUniform1i(u("uBlending"), blending);
  glUniform1f(u("uBlendWeight"), s.blendWeight);
  const MacrocellGrid* cells = blending ? f.blend[0].cells : f.activityCells;
  const bool skip = skipping_ && s.activityCells && cells;
  glUniform1i(u("uActivitySkip"), skip);
  if (skip) {
    setDims(u("uActivityCellCount"), cellCounts(*cells));
    glUniform1f(u("uActivityCellVoxels"), float(cells->cellVoxels));
  }
  bindTexture(kActivityUnit, GL_TEXTURE_3D, s.activity->texture.get());
  bindTexture(kBaselineUnit, GL_TEXTURE_3D, f.difference ? 0 : s.baseline.texture.get());
  bindTexture(kActivityCellsUnit, GL_TEXTURE_3D, skip ? s.activityCells->texture.get() : 0);
  bindTexture(kNextActivityUnit, GL_TEXTURE_3D, blending ? s.nextActivity->texture.get() : 0);
  bindTexture(kNextActivityCellsUnit, GL_TEXTURE_3D,
              blending && skip ? s.nextActivityCells->texture.get() : 0);
}

void GlRenderer::bindOwnTarget(int width, int height) {
  State& s = *state_;
  if (!s.framebuffer || s.targetWidth != width || s.targetHeight != height) {
    GLuint id = 0;
    glGenTextures(1, &id);
    s.target = Texture(id);
    glBindTexture(GL_TEXTURE_2D, id);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, width, height);
    glGenFramebuffers(1, &id);
    s.framebuffer = Framebuffer(id);
    glBindFramebuffer(GL_FRAMEBUFFER, id);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, s.target.get(), 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("--renderer gpu: this GPU cannot render into a " + std::to_string(width) + "×" +
                  std::to_string(height) + " float framebuffer");
    s.targetWidth = width;
    s.targetHeight = height;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, s.framebuffer.get());
}

void GlRenderer::render(const OrbitCamera& camera, const RenderParams& params, Frame& frame) {
  const ContextScope scope(context_.get());
  prepare();
  State& s = *state_;
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  bindOwnTarget(frame.width, frame.height);
  draw(camera, params, frame.width, frame.height);
  const auto row = static_cast<std::size_t>(frame.width) * 4;
  s.readback.resize(row * static_cast<std::size_t>(frame.height));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, frame.width, frame.height, GL_RGBA, GL_FLOAT, s.readback.data());
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
  checkGlError("reading the frame back");
  // GL's rows run bottom to top, the Frame's top to bottom.
  for (int y = 0; y < frame.height; ++y)
    std::memcpy(frame.pixel(0, y),
                s.readback.data() + row * static_cast<std::size_t>(frame.height - 1 - y),
                row * sizeof(float));
}

void GlRenderer::renderOffscreen(const OrbitCamera& camera, const RenderParams& params, int width,
                                 int height) {
  const ContextScope scope(context_.get());
  prepare();
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  bindOwnTarget(width, height);
  draw(camera, params, width, height);
  glFinish();
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
}

void GlRenderer::render(const OrbitCamera& camera, const RenderParams& params, GpuTarget& target) {
  const ContextScope scope(context_.get());
  prepare();
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer);
  draw(camera, params, target.width, target.height);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
}

}  // namespace boldray::gl
