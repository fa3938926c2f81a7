#include "boldray/figure/furniture.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include "boldray/figure/font_caches.h"
#include "boldray/util/error.h"

namespace boldray::figure {
namespace {

/// A number as a label: up to three significant digits, no trailing zeros ("3.1", "12", "0.5"),
/// and thousands whole ("1050").
std::string numberLabel(double v) {
  char text[32];
  std::snprintf(text, sizeof text, std::abs(v) >= 1000 ? "%.0f" : "%.3g", v);
  return text;
}

/// The colour a bar shows at `value`: the layer's own (its map at |value| / max), or nothing
/// where the value does not show (below its sign's threshold, or that sign hidden).
std::optional<Rgb> barColourAt(const ColourBar& bar, double value) {
  const bool negative = bar.negative && value < 0;
  const double magnitude = std::abs(value);
  const double threshold = negative ? bar.negativeThreshold : bar.threshold;
  if (bar.thresholded && !(magnitude >= threshold)) return std::nullopt;
  const Colormap& map = negative ? *bar.negative : *bar.positive;
  return map.lookup(std::min(1.0, magnitude / bar.maxMagnitude));
}

/// The values a bar spans, top and bottom: ±max when both signs show, else 0 to the sign's end.
std::pair<double, double> barRange(const ColourBar& bar) {
  const double max = bar.maxMagnitude;
  if (!bar.negative) return {max, 0};
  const bool positive = std::isfinite(bar.threshold),
             negative = std::isfinite(bar.negativeThreshold);
  if (positive && negative) return {max, -max};
  return positive ? std::pair{max, 0.0} : std::pair{0.0, -max};
}

void setColour(cairo_t* cr, const Rgb& c) {
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

/// A cairo context over a picture of `width`×`height` at its origin, with the furniture's sizes.
struct Canvas {
  cairo_t* cr;
  int width, height;
  double scale;  ///< sizes are for a 512-pixel picture, scaled by this
  Rgb ink;       ///< text and lines

  Canvas(cairo_t* context, int w, int h, const Rgb& background, double sizeScale)
      : cr(context),
        width(w),
        height(h),
        scale(sizeScale > 0 ? sizeScale : std::max(0.5, std::min(w, h) / 512.0)) {
    const double luminance = 0.2126 * background.r + 0.7152 * background.g + 0.0722 * background.b;
    ink = luminance < 0.5 ? Rgb{1, 1, 1} : Rgb{0, 0, 0};
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    // Unhinted metrics on every surface (an image's default hints them, a vector page's does
    // not): text measures the same, so the furniture sits on the same pixels in PNG, SVG and PDF.
    std::unique_ptr<cairo_font_options_t, decltype(&cairo_font_options_destroy)> options(
        cairo_font_options_create(), cairo_font_options_destroy);
    cairo_font_options_set_hint_metrics(options.get(), CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_hint_style(options.get(), CAIRO_HINT_STYLE_NONE);
    cairo_set_font_options(cr, options.get());
    cairo_set_font_size(cr, 13 * scale);
    cairo_set_line_width(cr, std::max(1.0, std::round(scale)));
  }
  double textWidth(const std::string& words) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, words.c_str(), &e);
    return e.x_advance;
  }
  /// Text centred on (x, y), or with its left edge at x when `leftAligned`; moved in so that it
  /// stays inside the picture.
  void text(const std::string& words, double x, double y, bool leftAligned = false) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, words.c_str(), &e);
    double left = leftAligned ? x : x - e.width / 2;
    left = std::max(2.0, std::min(left, width - e.width - 2));
    cairo_move_to(cr, left - e.x_bearing, y - e.height / 2 - e.y_bearing);
    cairo_show_text(cr, words.c_str());
  }
  /// A strip of `colours` (a row each, top first) at (x, y), `width` wide: an image painted
  /// pixel for pixel, so its colours are the 8-bit ones a PNG of the frame would hold, exactly,
  /// in a PNG and in what an SVG or PDF reader draws.
  void strip(int x, int y, int width, const std::vector<Rgb>& colours) {
    cairo_surface_t* image =
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, static_cast<int>(colours.size()));
    unsigned char* data = cairo_image_surface_get_data(image);
    const int stride = cairo_image_surface_get_stride(image);
    auto byte = [](float v) { return std::uint32_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255)); };
    for (std::size_t row = 0; row < colours.size(); ++row) {
      const Rgb& c = colours[row];
      auto* words =
          reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(row) * stride);
      std::fill_n(words, width, 0xFF000000u | byte(c.r) << 16 | byte(c.g) << 8 | byte(c.b));
    }
    cairo_surface_mark_dirty(image);
    cairo_save(cr);
    cairo_set_source_surface(cr, image, x, y);
    cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
    cairo_rectangle(cr, x, y, width, static_cast<double>(colours.size()));
    cairo_fill(cr);
    cairo_restore(cr);
    cairo_surface_destroy(image);  // the context holds it while it needs it
  }
};

/// One colour bar with its right edge (labels included) at `right`.
FurnitureLayout::Bar drawBar(Canvas& canvas, const ColourBar& bar, double right) {
  cairo_t* cr = canvas.cr;
  const double s = canvas.scale;
  FurnitureLayout::Bar out;
  std::tie(out.top, out.bottom) = barRange(bar);
  std::vector<double> values{out.top, out.bottom};  // the labelled values: the ends, 0, thresholds
  if (out.top > 0 && out.bottom < 0) values.push_back(0);
  std::vector<double> thresholds;
  if (bar.thresholded) {
    if (out.top > 0 && bar.threshold > 0 && bar.threshold < out.top)
      thresholds.push_back(bar.threshold);
    const double negative = bar.negative ? bar.negativeThreshold : bar.threshold;
    if (out.bottom < 0 && negative > 0 && -negative > out.bottom) thresholds.push_back(-negative);
  }
  double labelWidth = 0;
  for (const auto* list : {&values, &thresholds})
    for (double v : *list) labelWidth = std::max(labelWidth, canvas.textWidth(numberLabel(v)));
  out.width = int(std::lround(14 * s));
  out.height = int(std::lround(0.42 * canvas.height));
  out.x = int(std::lround(right - labelWidth - 10 * s)) - out.width;
  out.y = (canvas.height - out.height) / 2;
  // The strip: each row the colour at its centre's value (grey where nothing shows).
  const Rgb hidden{0.5f, 0.5f, 0.5f};
  auto valueAt = [&](double row) {
    return out.top + (out.bottom - out.top) * (row - out.y) / out.height;
  };
  std::vector<Rgb> colours;
  for (int y = out.y; y < out.y + out.height; ++y)
    colours.push_back(barColourAt(bar, valueAt(y + 0.5)).value_or(hidden));
  canvas.strip(out.x, out.y, out.width, colours);
  // Its frame, outside the strip.
  setColour(cr, canvas.ink);
  const double line = cairo_get_line_width(cr);
  cairo_rectangle(cr, out.x - line / 2, out.y - line / 2, out.width + line, out.height + line);
  cairo_stroke(cr);
  // Ticks and labels: the ends, 0 between two signs, and each threshold.
  auto rowOf = [&](double value) {
    return out.y + (value - out.top) / (out.bottom - out.top) * out.height;
  };
  auto tick = [&](double value, bool record) {
    const double y = std::round(rowOf(value)) + 0.5;
    cairo_move_to(cr, out.x + out.width, y);
    cairo_line_to(cr, out.x + out.width + 5 * s, y);
    cairo_stroke(cr);
    canvas.text(numberLabel(value), out.x + out.width + 8 * s, y, true);
    if (record) out.tickRows.push_back(int(std::floor(y)));
  };
  for (double v : values) tick(v, false);
  for (double v : thresholds) tick(v, true);
  canvas.text(bar.title, out.x + out.width / 2.0, out.y - 14 * s);
  return out;
}

/// A round length (1, 2 or 5 × 10^k mm) no longer than `mm`.
double roundLength(double mm) {
  const double decade = std::pow(10.0, std::floor(std::log10(mm)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * decade <= mm) return m * decade;
  return decade;
}

}  // namespace

ColourBar colourBarOf(const FunctionalLayer& layer, std::string title) {
  ColourBar bar;
  bar.title = std::move(title);
  bar.positive = layer.colormap;
  bar.negative = layer.negativeColormap;
  bar.maxMagnitude = layer.maxMagnitude;
  bar.threshold = layer.threshold;
  bar.negativeThreshold = layer.negativeColormap ? layer.negativeThreshold : layer.threshold;
  // Dual coding: the threshold is the opacity map's, not the colour's values.
  bar.thresholded = layer.opacityMap == nullptr;
  return bar;
}

std::vector<ColourBar> colourBarsOf(const Scene& scene, RenderMode mode,
                                    const std::string& activityTitle,
                                    const std::vector<std::string>& overlayTitles) {
  std::vector<ColourBar> bars;
  if (mode != RenderMode::Structural && scene.functional.colormap)
    bars.push_back(colourBarOf(scene.functional, activityTitle));
  for (std::size_t i = scene.overlays.size(); i-- > 0;) {
    const OverlayLayer& layer = scene.overlays[i];
    if (!layer.labels)
      bars.push_back(colourBarOf(layer.map, i < overlayTitles.size() ? overlayTitles[i] : ""));
  }
  return bars;
}

std::string directionLetters(Vec3 d) {
  const std::array<std::pair<double, char>, 3> parts{
      {{d.x, d.x >= 0 ? 'R' : 'L'}, {d.y, d.y >= 0 ? 'A' : 'P'}, {d.z, d.z >= 0 ? 'S' : 'I'}}};
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return std::abs(parts[a].first) > std::abs(parts[b].first); });
  std::string letters(1, parts[order[0]].second);
  const double length = std::sqrt(dot(d, d));
  // sin 22.5°: the second axis is named once the direction leans towards it by more than that.
  if (length > 0 && std::abs(parts[order[1]].first) / length > 0.38268)
    letters += parts[order[1]].second;
  return letters;
}

double millimetresPerPixel(const OrbitCamera& camera, const CameraFrame& frame) {
  const Vec3 target =
      camera.targetWorld + frame.rightWorld * camera.panRightMm + frame.upWorld * camera.panUpMm;
  const double depth = dot(target - frame.eyeWorld, frame.forwardWorld);
  return 2 * depth * frame.tanHalfFovY / frame.height;
}

FurnitureLayout drawFurniture(cairo_t* cr, int width, int height, const Furniture& furniture,
                              const OrbitCamera& camera, const CameraFrame& frame) {
  if (width <= 0 || height <= 0) return {};
  keepFontCaches();
  cairo_save(cr);
  Canvas canvas(cr, width, height, furniture.background, furniture.scale);
  const double s = canvas.scale;
  FurnitureLayout layout;
  double right = width - 6 * s;
  for (const ColourBar& bar : furniture.colourBars) {
    if (!bar.positive) continue;
    layout.bars.push_back(drawBar(canvas, bar, right));
    right = layout.bars.back().x - 14 * s;
  }
  setColour(cr, canvas.ink);
  if (furniture.orientationLabels) {
    cairo_save(cr);
    cairo_set_font_size(cr, 18 * s);
    const double margin = 14 * s;
    // The right edge's label stays left of the colour bars.
    const double rightEdge = layout.bars.empty() ? width : layout.bars.back().x - 24 * s;
    const std::array<std::pair<Vec3, std::array<double, 2>>, 4> edges{{
        {frame.rightWorld * -1.0, {margin, height / 2.0}},
        {frame.rightWorld, {rightEdge - margin, height / 2.0}},
        {frame.upWorld, {width / 2.0, margin}},
        {frame.upWorld * -1.0, {width / 2.0, height - margin}},
    }};
    for (const auto& [direction, at] : edges) {
      layout.edgeLabels.push_back({directionLetters(direction), at[0], at[1]});
      canvas.text(layout.edgeLabels.back().text, at[0], at[1]);
    }
    cairo_restore(cr);
  }
  if (furniture.scaleBarMm != 0) {
    const double mmPerPixel = millimetresPerPixel(camera, frame);
    const double mm =
        furniture.scaleBarMm > 0 ? furniture.scaleBarMm : roundLength(0.2 * width * mmPerPixel);
    const int length = int(std::lround(mm / mmPerPixel));
    layout.scaleBarMm = mm;
    layout.scaleBarX0 = int(std::lround(16 * s));
    layout.scaleBarX1 = layout.scaleBarX0 + length;
    layout.scaleBarY = int(std::lround(height - 20 * s));
    const double thickness = std::max(2.0, std::round(3 * s));
    cairo_rectangle(cr, layout.scaleBarX0, layout.scaleBarY, length, thickness);
    cairo_fill(cr);
    canvas.text(numberLabel(mm) + " mm", layout.scaleBarX0 + length / 2.0,
                layout.scaleBarY - 10 * s);
  }
  if (!furniture.cornerLabel.empty()) canvas.text(furniture.cornerLabel, 6 * s, 12 * s, true);
  if (!furniture.caption.empty()) canvas.text(furniture.caption, width / 2.0, height - 14 * s);
  if (!furniture.title.empty()) {
    cairo_save(cr);
    cairo_set_font_size(cr, 20 * s);
    canvas.text(furniture.title, width / 2.0, 20 * s);
    cairo_restore(cr);
  }
  cairo_restore(cr);
  if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
    throw Error(std::string("drawing the furniture failed: ") +
                cairo_status_to_string(cairo_status(cr)));
  return layout;
}

}  // namespace boldray::figure
