#include "boldray/figure/design_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "boldray/figure/font_caches.h"
#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"

namespace boldray::figure {
namespace {

using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using Context = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* bytes = static_cast<std::vector<std::uint8_t>*>(closure);
  bytes->insert(bytes->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

void writeDesignPng(const std::string& path, const model::DesignMatrix& design) {
  keepFontCaches();
  const auto columns = int(design.columnCount());
  const auto rows = int(design.rows);
  // Room for the names (written at 45°) above, the scans' numbers at the left.
  constexpr int kColumnWidth = 28, kLeft = 48, kTop = 120, kMargin = 12, kFontSize = 11;
  const int rowHeight = std::max(1, 480 / std::max(1, rows));
  const int width = kLeft + columns * kColumnWidth + kMargin + 40;
  const int height = kTop + rows * rowHeight + kMargin;
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height),
                  cairo_surface_destroy);
  Context cr(cairo_create(surface.get()), cairo_destroy);
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  const std::vector<std::vector<double>> greys = model::designGreys(design);
  for (int c = 0; c < columns; ++c) {
    for (int t = 0; t < rows; ++t) {
      const double grey = greys[std::size_t(c)][std::size_t(t)];
      cairo_set_source_rgb(cr.get(), grey, grey, grey);
      cairo_rectangle(cr.get(), kLeft + c * kColumnWidth, kTop + t * rowHeight, kColumnWidth,
                      rowHeight);
      cairo_fill(cr.get());
    }
  }
  cairo_set_source_rgb(cr.get(), 0, 0, 0);
  cairo_set_line_width(cr.get(), 1);
  cairo_rectangle(cr.get(), kLeft - 0.5, kTop - 0.5, columns * kColumnWidth + 1,
                  rows * rowHeight + 1);
  cairo_stroke(cr.get());
  cairo_select_font_face(cr.get(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr.get(), kFontSize);
  for (int c = 0; c < columns; ++c) {  // the names, rising to the right from each column
    cairo_save(cr.get());
    cairo_move_to(cr.get(), kLeft + c * kColumnWidth + kColumnWidth / 2.0, kTop - 6);
    cairo_rotate(cr.get(), -M_PI / 4);
    cairo_show_text(cr.get(), design.names[std::size_t(c)].c_str());
    cairo_restore(cr.get());
  }
  const int step = rows > 100 ? 20 : rows > 40 ? 10 : 5;
  for (int t = 0; t < rows; t += step) {  // the scans' numbers, right-aligned
    const std::string label = std::to_string(t);
    cairo_text_extents_t e;
    cairo_text_extents(cr.get(), label.c_str(), &e);
    cairo_move_to(cr.get(), kLeft - 6 - e.x_advance, kTop + t * rowHeight + rowHeight / 2.0 + 4);
    cairo_show_text(cr.get(), label.c_str());
  }
  cairo_surface_flush(surface.get());
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
    throw Error(path +
                ": drawing the design failed: " + cairo_status_to_string(cairo_status(cr.get())));
  std::vector<std::uint8_t> png;
  if (cairo_surface_write_to_png_stream(surface.get(), appendBytes, &png) != CAIRO_STATUS_SUCCESS)
    throw Error(path + ": the design's PNG could not be encoded");
  io::writeFileAtomically(path, png);
}

}  // namespace boldray::figure
