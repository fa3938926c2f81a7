#include "boldray/figure/figure_canvas.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "boldray/figure/font_caches.h"
#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"

namespace boldray::figure {
namespace {

using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using Context = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

/// An 8-bit RGB image as a cairo image surface (xRGB words).
Surface surfaceOf(const io::Rgb8Image& image) {
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height),
                  cairo_surface_destroy);
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    const std::uint8_t* rgb = image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3;
    for (int x = 0; x < image.width; ++x, rgb += 3)
      row[x] = 0xFF000000u | std::uint32_t(rgb[0]) << 16 | std::uint32_t(rgb[1]) << 8 | rgb[2];
  }
  cairo_surface_mark_dirty(surface.get());
  return surface;
}

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* bytes = static_cast<std::vector<std::uint8_t>*>(closure);
  bytes->insert(bytes->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

std::string lowerExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

}  // namespace

/// Everything drawn: the page's pixels, drawn as each step came, and the steps themselves,
/// drawn again onto an SVG or PDF page. (Not a cairo recording surface played back: cairo 1.16's
/// SVG surface keeps a reference to a recording it paints, which its static data's reset at exit
/// then asserts on.)
struct FigureCanvas::Recording {
  Surface raster{nullptr, cairo_surface_destroy};
  Context cr{nullptr, cairo_destroy};
  std::vector<Surface> views;  ///< the placed images
  std::vector<std::function<FurnitureLayout(cairo_t*)>> steps;

  FurnitureLayout add(std::function<FurnitureLayout(cairo_t*)> step) {
    steps.push_back(std::move(step));
    cairo_save(cr.get());
    const FurnitureLayout layout = steps.back()(cr.get());
    cairo_restore(cr.get());
    return layout;
  }
};

FigureCanvas::FigureCanvas(int width, int height, const Rgb& background)
    : recording_(std::make_unique<Recording>()), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 32768 || height > 32768)
    throw Error("a figure of " + std::to_string(width) + "x" + std::to_string(height) +
                " pixels: each side must be 1 to 32768");
  keepFontCaches();
  recording_->raster.reset(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  recording_->cr.reset(cairo_create(recording_->raster.get()));
  recording_->add([background](cairo_t* cr) {
    cairo_set_source_rgb(cr, background.r, background.g, background.b);
    cairo_paint(cr);
    return FurnitureLayout{};
  });
}

FigureCanvas::~FigureCanvas() = default;

FurnitureLayout FigureCanvas::placeView(const io::Rgb8Image& view, int x, int y,
                                        const Furniture& furniture, const OrbitCamera& camera,
                                        const CameraFrame& frame) {
  recording_->views.push_back(surfaceOf(view));
  cairo_surface_t* image = recording_->views.back().get();
  const int width = view.width, height = view.height;
  return recording_->add([=](cairo_t* cr) {
    cairo_translate(cr, x, y);
    cairo_set_source_surface(cr, image, 0, 0);
    // Pixel for pixel where the page is drawn at its size; a reader's zoom shows the pixels.
    cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
    cairo_rectangle(cr, 0, 0, width, height);
    cairo_fill(cr);
    return drawFurniture(cr, width, height, furniture, camera, frame);
  });
}

FurnitureLayout FigureCanvas::drawOver(const Furniture& furniture, const OrbitCamera& camera,
                                       const CameraFrame& frame) {
  const int width = width_, height = height_;
  return recording_->add(
      [=](cairo_t* cr) { return drawFurniture(cr, width, height, furniture, camera, frame); });
}

io::Rgb8Image FigureCanvas::pixels() const {
  cairo_surface_t* target = recording_->raster.get();
  cairo_surface_flush(target);
  if (cairo_status(recording_->cr.get()) != CAIRO_STATUS_SUCCESS)
    throw Error(std::string("drawing the figure failed: ") +
                cairo_status_to_string(cairo_status(recording_->cr.get())));
  io::Rgb8Image image;
  image.width = width_, image.height = height_;
  image.rgb.resize(static_cast<std::size_t>(width_) * height_ * 3);
  const unsigned char* data = cairo_image_surface_get_data(target);
  const int stride = cairo_image_surface_get_stride(target);
  for (int y = 0; y < height_; ++y) {
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    std::uint8_t* rgb = image.rgb.data() + static_cast<std::size_t>(y) * width_ * 3;
    for (int x = 0; x < width_; ++x, rgb += 3)
      rgb[0] = std::uint8_t(row[x] >> 16), rgb[1] = std::uint8_t(row[x] >> 8),
      rgb[2] = std::uint8_t(row[x]);
  }
  return image;
}

bool isVectorFigurePath(const std::string& path) {
  const std::string extension = lowerExtension(path);
  return extension == ".svg" || extension == ".pdf";
}

void FigureCanvas::write(const std::string& path, double dpi) const {
  if (!isVectorFigurePath(path)) return io::writePng(path, pixels(), dpi);
  // A pixel is 72/dpi points (a CSS pixel, 1/96 inch, without --dpi).
  const double points = 72.0 / (dpi > 0 ? dpi : 96.0);
  std::vector<std::uint8_t> bytes;
  Surface page(lowerExtension(path) == ".svg"
                   ? cairo_svg_surface_create_for_stream(appendBytes, &bytes, width_ * points,
                                                         height_ * points)
                   : cairo_pdf_surface_create_for_stream(appendBytes, &bytes, width_ * points,
                                                         height_ * points),
               cairo_surface_destroy);
  {
    Context cr(cairo_create(page.get()), cairo_destroy);
    cairo_scale(cr.get(), points, points);
    for (const auto& step : recording_->steps) {
      cairo_save(cr.get());
      step(cr.get());
      cairo_restore(cr.get());
    }
    cairo_show_page(cr.get());
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
      throwFileError(path, "",
                     std::string("drawing the figure failed: ") +
                         cairo_status_to_string(cairo_status(cr.get())));
  }
  cairo_surface_finish(page.get());  // the last bytes reach `bytes` here
  if (cairo_surface_status(page.get()) != CAIRO_STATUS_SUCCESS)
    throwFileError(path, "",
                   std::string("writing the figure failed: ") +
                       cairo_status_to_string(cairo_surface_status(page.get())));
  io::writeFileAtomically(path, bytes);
}

FurnitureLayout drawFurniture(io::Rgb8Image& image, const Furniture& furniture,
                              const OrbitCamera& camera, const CameraFrame& frame) {
  if (image.width <= 0 || image.height <= 0) return {};
  FigureCanvas canvas(image.width, image.height, furniture.background);
  const FurnitureLayout layout = canvas.placeView(image, 0, 0, furniture, camera, frame);
  image = canvas.pixels();
  return layout;
}

}  // namespace boldray::figure
