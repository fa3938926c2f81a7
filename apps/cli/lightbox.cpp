// `boldray figure --lightbox AXIS:N` and `--slices x=MM,y=MM,z=MM`: the anatomy and its layers in
// slices of world space, drawn by the viewer's slice code (apps/viewer/slices.h: the same planes,
// windowing, activity and layers as its slice views), laid out in a mosaic with the figure's
// furniture. Left and right come from each plane's world axes, never from the file's storage.

#include "lightbox.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "boldray/figure/figure_canvas.h"
#include "boldray/util/error.h"
#include "boldray/util/parse.h"
#include "slices.h"

namespace boldray::cli {
namespace {

using viewer::SliceAxis;

struct SliceAt {
  SliceAxis axis;
  double mm;  ///< the plane's world coordinate along its axis
};

int axisIndex(SliceAxis axis) {
  return axis == SliceAxis::Sagittal ? 0 : axis == SliceAxis::Coronal ? 1 : 2;
}

std::string axisLetter(SliceAxis axis) {
  return axis == SliceAxis::Sagittal ? "x" : axis == SliceAxis::Coronal ? "y" : "z";
}

/// The slices `--lightbox AXIS:N` (N evenly spaced over `extent(AXIS)`, where the anatomy shows)
/// or `--slices x=MM,y=MM,z=MM` (each given) names.
std::vector<SliceAt> parseSlices(
    const std::string& lightbox, const std::string& slices,
    const std::function<std::pair<double, double>(SliceAxis)>& extent) {
  std::vector<SliceAt> out;
  if (!lightbox.empty()) {
    const auto colon = lightbox.find(':');
    const std::string name = lightbox.substr(0, colon);
    const auto count = colon == std::string::npos ? std::optional<double>(12)
                                                  : parseNumber(lightbox.substr(colon + 1));
    const SliceAxis axis =
        name == "axial"     ? SliceAxis::Axial
        : name == "coronal" ? SliceAxis::Coronal
        : name == "sagittal"
            ? SliceAxis::Sagittal
            : throw Error("--lightbox: '" + name + "' is not axial, coronal or sagittal");
    if (!count || *count < 1 || *count > 100 || *count != std::floor(*count))
      throw Error("--lightbox " + lightbox + ": the number of slices must be 1 to 100");
    const int n = static_cast<int>(*count);
    const auto [first, last] = extent(axis);
    // Inside the extent by half a step at each end: its ends are a sliver of scalp.
    for (int i = 0; i < n; ++i) out.push_back({axis, first + (last - first) * (i + 0.5) / n});
    return out;
  }
  std::stringstream items(slices);
  for (std::string item; std::getline(items, item, ',');) {
    const auto equals = item.find('=');
    const auto mm =
        equals == std::string::npos ? std::nullopt : parseNumber(item.substr(equals + 1));
    const std::string name = item.substr(0, equals);
    if (!mm || (name != "x" && name != "y" && name != "z"))
      throw Error("--slices: '" + item + "' is not x=MM, y=MM or z=MM (world mm)");
    out.push_back({name == "x"   ? SliceAxis::Sagittal
                   : name == "y" ? SliceAxis::Coronal
                                 : SliceAxis::Axial,
                   *mm});
  }
  if (out.empty() || out.size() > 100) throw Error("--slices: give 1 to 100 slices");
  return out;
}

/// A camera frame for a slice, as the furniture reads one: the plane's right and up, and a
/// pixel of the plane's size at the orbit centre's depth (an orthographic view).
CameraFrame sliceFrame(const viewer::SlicePlane& plane, OrbitCamera& camera) {
  CameraFrame frame;
  frame.width = plane.width, frame.height = plane.height;
  frame.aspect = double(plane.width) / plane.height;
  frame.rightWorld = normalize(plane.uWorld);
  frame.upWorld = normalize(plane.vWorld) * -1.0;  // v runs down the rows
  frame.forwardWorld = cross(frame.rightWorld, frame.upWorld) * -1.0;
  frame.tanHalfFovY = 1;
  const double depth = length(plane.uWorld) * plane.height / 2;  // millimetresPerPixel = |u|
  frame.eyeWorld = Vec3{0, 0, 0};
  camera = OrbitCamera{};
  camera.targetWorld = frame.forwardWorld * depth;
  return frame;
}

/// A study drawn as the viewer's slices draw it: its session (the scene `request` asks for),
/// the viewer's colour maps and the settings of that scene at its most active time point.
class SliceStudy {
 public:
  SliceStudy(std::unique_ptr<engine::Study> study, const LightboxRequest& request)
      : request_(request) {
    session_.load = study->options();
    session_.study = std::move(study);
    engine::Study& s = *session_.study;
    session_.resources = s.makeScene(request.appearance, 0);
    session_.setClustered(session_.resources->clustered);
    if (s.hasFunctional())
      session_.mostActiveTime = s.mostActiveTimePoint(
          session_.resources->scene.functional.threshold, session_.resources->clustered.get());
    // The colour maps by name, as the viewer holds them (and the scene's own, if a file).
    for (const std::string& name : availableColormaps()) colormaps_.push_back(loadColormap(name));
    const Scene& scene = session_.resources->scene;
    for (const Colormap* map :
         {scene.anatomy.colormap, scene.functional.colormap, scene.functional.negativeColormap})
      if (map && std::none_of(colormaps_.begin(), colormaps_.end(),
                              [&](const Colormap& c) { return c.name() == map->name(); }))
        colormaps_.push_back(*map);
    settings_ = viewer::defaultSettings(session_, colormaps_);
    if (request.time) settings_.time = static_cast<std::int64_t>(std::llround(*request.time));
    if (!s.hasFunctional()) settings_.mode = RenderMode::Structural;
  }

  /// The slice along `axis` at `mm` through the head's centre, `pixels` on its longer side.
  viewer::SlicePlane planeAt(SliceAxis axis, double mm, int pixels) const {
    Vec3 through = session_.study->framedSphereWorld().centreWorld;
    through[axisIndex(axis)] = mm;
    return viewer::slicePlane(session_.data().anatomy.grid, axis, through, request_.radiological,
                              pixels);
  }

  /// Where the anatomy shows along `axis`: the first and last of 65 small slices over the head
  /// with 1 % of their pixels above black.
  std::pair<double, double> extent(SliceAxis axis) const {
    const SphereWorld head = session_.study->framedSphereWorld();
    const double centre = head.centreWorld[axisIndex(axis)];
    double first = centre + head.radiusMm, last = centre - head.radiusMm;
    for (int i = 0; i <= 64; ++i) {
      const double mm = centre - head.radiusMm + 2 * head.radiusMm * i / 64;
      const std::vector<std::uint8_t>& rgba =
          viewer::sliceLayers(session_, settings_, colormaps_, planeAt(axis, mm, 64)).anatomyRgba;
      std::size_t lit = 0;
      for (std::size_t p = 0; p < rgba.size(); p += 4)
        lit += std::max({rgba[p], rgba[p + 1], rgba[p + 2]}) > 0;
      if (lit * 100 >= rgba.size() / 4) first = std::min(first, mm), last = std::max(last, mm);
    }
    if (first > last) first = last = centre;  // nothing shows: the centre
    return {first, last};
  }

  /// The anatomy, activity and layers in `plane`, as the viewer's slice view shows them.
  io::Rgb8Image draw(const viewer::SlicePlane& plane) const {
    const viewer::SliceLayers layers = viewer::sliceLayers(session_, settings_, colormaps_, plane);
    const std::vector<std::uint8_t> rgba = viewer::compositeSlice(
        layers, session_, settings_, colormaps_, {}, session_.resources->scene.overlays);
    io::Rgb8Image image;
    image.width = plane.width, image.height = plane.height;
    image.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
    for (std::size_t i = 0; i < static_cast<std::size_t>(image.width) * image.height; ++i)
      std::copy_n(&rgba[4 * i], 3, &image.rgb[3 * i]);
    return image;
  }

  /// The colour bars of what the slices show.
  std::vector<figure::ColourBar> colourBars() const {
    const double time = static_cast<double>(viewer::shownTimePoint(settings_));
    return figure::colourBarsOf(session_.resources->scene, settings_.mode,
                                engine::activityTitle(*session_.study, time),
                                request_.overlayTitles);
  }

 private:
  const LightboxRequest& request_;
  viewer::Session session_;
  std::vector<Colormap> colormaps_;
  viewer::ViewSettings settings_;
};

}  // namespace

LightboxWritten writeLightbox(const std::string& path, std::unique_ptr<engine::Study> study,
                              const LightboxRequest& request) {
  const SliceStudy slicer(std::move(study), request);
  const std::vector<SliceAt> slices = parseSlices(
      request.lightbox, request.slices, [&](SliceAxis axis) { return slicer.extent(axis); });
  std::vector<viewer::SlicePlane> planes;
  std::vector<io::Rgb8Image> images;
  int cellWidth = 0, cellHeight = 0;
  for (const SliceAt& slice : slices) {
    planes.push_back(slicer.planeAt(slice.axis, slice.mm, request.slicePixels));
    images.push_back(slicer.draw(planes.back()));
    cellWidth = std::max(cellWidth, planes.back().width);
    cellHeight = std::max(cellHeight, planes.back().height);
  }
  // A square-ish mosaic of a lightbox, a row of slices given by position.
  const int n = static_cast<int>(images.size());
  const int columns =
      request.slices.empty() ? static_cast<int>(std::ceil(std::sqrt(double(n)))) : n;
  const int rows = (n + columns - 1) / columns;
  const double scale = std::max(0.5, std::min(cellWidth, cellHeight) / 512.0);
  const int margin = request.figure.colorbar ? static_cast<int>(std::lround(140 * scale)) : 0;
  const int band = request.figure.title.empty() ? 0 : static_cast<int>(std::lround(40 * scale));
  const int foot = request.figure.caption.empty() ? 0 : static_cast<int>(std::lround(28 * scale));
  const Rgb background{0, 0, 0};
  figure::FigureCanvas canvas(columns * cellWidth + margin, rows * cellHeight + band + foot,
                              background);
  for (int i = 0; i < n; ++i) {
    figure::Furniture own;
    own.orientationLabels = request.figure.orientationLabels;
    own.scaleBarMm = i == 0 ? request.figure.scaleBarMm : 0;
    own.cornerLabel =
        axisLetter(slices[i].axis) + " = " + numberText(std::round(slices[i].mm * 10) / 10);
    own.background = background;
    own.scale = scale;
    OrbitCamera camera;
    const CameraFrame frame = sliceFrame(planes[i], camera);
    const int x = (i % columns) * cellWidth + (cellWidth - images[i].width) / 2;
    const int y = band + (i / columns) * cellHeight + (cellHeight - images[i].height) / 2;
    canvas.placeView(images[i], x, y, own, camera, frame);
  }
  figure::Furniture shared;
  if (request.figure.colorbar) shared.colourBars = slicer.colourBars();
  shared.title = request.figure.title;
  shared.caption = request.figure.caption;
  shared.scale = scale;
  shared.background = background;
  OrbitCamera camera;
  canvas.drawOver(shared, camera, cameraFrame(camera, canvas.width(), canvas.height()));
  canvas.write(path, request.figure.dpi);
  return {canvas.width(), canvas.height(), n};
}

}  // namespace boldray::cli
