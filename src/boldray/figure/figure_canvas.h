#pragma once
// A figure's page: rendered views placed on it, furniture drawn over them, written as a PNG
// (pixels, with its resolution recorded) or as SVG or PDF (the views embedded as images at
// their pixels, the furniture as vectors and text). Each step is drawn on the page's pixels as it
// comes and kept, to be drawn again onto an SVG or PDF page: every format shows the same figure.

#include <memory>
#include <string>

#include "boldray/figure/furniture.h"

namespace boldray::figure {

class FigureCanvas {
 public:
  /// A page of `width`×`height` pixels filled with `background`.
  FigureCanvas(int width, int height, const Rgb& background);
  ~FigureCanvas();
  FigureCanvas(const FigureCanvas&) = delete;
  FigureCanvas& operator=(const FigureCanvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  /// `view` with its top-left corner at (x, y), and `furniture` over it (`camera` and `frame`:
  /// the view's, for its directions and scale).
  FurnitureLayout placeView(const io::Rgb8Image& view, int x, int y, const Furniture& furniture,
                            const OrbitCamera& camera, const CameraFrame& frame);
  /// `furniture` over the whole page (a figure's shared colour bars and title).
  FurnitureLayout drawOver(const Furniture& furniture, const OrbitCamera& camera,
                           const CameraFrame& frame);

  /// The page's pixels.
  io::Rgb8Image pixels() const;
  /// Writes the page to `path`: .svg or .pdf as vectors (`dpi` sets the page's size: a pixel is
  /// 72/dpi points), else PNG (`dpi` recorded in its pHYs chunk; 0: none). Atomically.
  void write(const std::string& path, double dpi) const;

 private:
  struct Recording;
  std::unique_ptr<Recording> recording_;
  int width_, height_;
};

/// Whether `path` names a vector format FigureCanvas::write writes (.svg, .pdf).
bool isVectorFigurePath(const std::string& path);

}  // namespace boldray::figure
