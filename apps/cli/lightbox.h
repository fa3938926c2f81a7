#pragma once
// `boldray figure --lightbox AXIS:N` / `--slices x=MM,y=MM,z=MM`: a mosaic of slices with the
// figure's furniture (lightbox.cpp says how).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boldray/engine/study.h"
#include "boldray/figure/study_figure.h"

namespace boldray::cli {

struct LightboxRequest {
  engine::AppearanceOptions appearance;
  std::string lightbox;  ///< AXIS:N (axial, coronal, sagittal); or
  std::string slices;    ///< x=MM,y=MM,z=MM (each a slice, world mm)
  std::optional<double> time;
  bool radiological = false;  ///< the patient's left on the right (neurological: on the left)
  int slicePixels = 256;      ///< a slice's longer side
  std::vector<std::string> overlayTitles;
  figure::FigureRequest figure;  ///< its furniture, title and dpi (not its layout)
};

struct LightboxWritten {
  int width = 0, height = 0, slices = 0;
};

/// Draws the slices `request` names of `study` (taken) and writes the mosaic to `path`.
LightboxWritten writeLightbox(const std::string& path, std::unique_ptr<engine::Study> study,
                              const LightboxRequest& request);

}  // namespace boldray::cli
