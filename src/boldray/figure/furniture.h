#pragma once
// A picture's furniture (what a figure for a paper needs besides the volume): a colour bar per
// layer, with a tick at each threshold and ± halves when signed; the anatomical direction at
// each edge of the view; a scale bar in mm at the depth of the orbit's centre; a title. Drawn
// with cairo, so the same furniture is pixels in a PNG and vectors in SVG or PDF; the bars'
// colours are the colour map's own entries at 8 bits, unantialiased, so a test can read them
// back.

#include <string>
#include <vector>

#include "boldray/appearance/colormap.h"
#include "boldray/io/png.h"
#include "boldray/render/camera.h"
#include "boldray/render/scene.h"

typedef struct _cairo cairo_t;  // cairo.h's own declaration (cairo stays out of the interface)

namespace boldray::figure {

/// One layer's colour bar: the values its colours stand for and where it shows nothing.
struct ColourBar {
  std::string title;                   ///< the layer and its units: "z", "% signal change"
  const Colormap* positive = nullptr;  ///< positive values (or |value| without `negative`)
  const Colormap* negative = nullptr;  ///< null: one map over |value|
  double maxMagnitude = 1;             ///< |value| at the map's end
  /// Below these magnitudes nothing shows (the bar is grey there, with a tick at each);
  /// +infinity hides that sign; 0 with `thresholded` false: every value shows.
  double threshold = 0, negativeThreshold = 0;
  bool thresholded = true;
};

/// The colour bar of a functional layer (the run's activity or a map layer) titled `title`.
ColourBar colourBarOf(const FunctionalLayer& layer, std::string title);

/// The bars of what `scene` shows in `mode`: the activity's (titled `activityTitle`) when the
/// mode shows it, nearest the right edge, then each map layer's (`overlayTitles[i]`; label
/// layers have none), the top layer's first.
std::vector<ColourBar> colourBarsOf(const Scene& scene, RenderMode mode,
                                    const std::string& activityTitle,
                                    const std::vector<std::string>& overlayTitles);

struct Furniture {
  std::vector<ColourBar> colourBars;  ///< from the right edge leftwards
  bool orientationLabels = false;     ///< R/L, A/P, S/I at the middle of each edge
  double scaleBarMm = 0;    ///< 0: none; < 0: a round length of about a fifth of the width
  Rgb background;           ///< the picture's: text is white on dark, black on light
  std::string title;        ///< centred at the top; empty: none
  std::string cornerLabel;  ///< at the top left (a slice's position); empty: none
  std::string caption;      ///< centred at the bottom (a figure's caption); empty: none
  /// Sizes are for a 512-pixel picture, scaled by this (0: by the image's smaller side / 512; a
  /// figure of several views gives its views' scale, so its text matches theirs).
  double scale = 0;
};

/// Where each piece was drawn (pixels, y down), for a caller placing more and for the tests.
struct FurnitureLayout {
  struct Bar {
    int x = 0, y = 0, width = 0, height = 0;  ///< the coloured strip, inside its frame
    double top = 0, bottom = 0;  ///< the values at its top and bottom edges (linear between)
    std::vector<int> tickRows;   ///< a row per threshold tick
  };
  std::vector<Bar> bars;
  struct Label {
    std::string text;
    double x = 0, y = 0;  ///< its centre
  };
  std::vector<Label> edgeLabels;  ///< left, right, top, bottom (orientation labels)
  int scaleBarX0 = 0, scaleBarX1 = 0, scaleBarY = 0;  ///< [x0, x1) at row y; x1 = x0: none
  double scaleBarMm = 0;
};

/// The anatomical direction of world direction `directionWorld` (RAS+), as the letters of its
/// largest component and, when it is more than 22.5° off that axis, the next: "R", "LA", "S".
std::string directionLetters(Vec3 directionWorld);

/// Millimetres one pixel spans at the depth of the orbit's centre (`camera`, panned).
double millimetresPerPixel(const OrbitCamera& camera, const CameraFrame& frame);

/// Draws `furniture` with `cr` over a `width`×`height` picture at its origin (the picture
/// `frame` describes) and says where. Any cairo surface: an image, a recording, SVG, PDF.
FurnitureLayout drawFurniture(cairo_t* cr, int width, int height, const Furniture& furniture,
                              const OrbitCamera& camera, const CameraFrame& frame);

/// The same over an 8-bit image (figure_canvas.h draws it through a FigureCanvas).
FurnitureLayout drawFurniture(io::Rgb8Image& image, const Furniture& furniture,
                              const OrbitCamera& camera, const CameraFrame& frame);

}  // namespace boldray::figure
