#include "boldray/render/scene.h"

namespace boldray {

std::string_view renderModeName(RenderMode mode) {
  switch (mode) {
    case RenderMode::Structural:
      return "structural";
    case RenderMode::Functional:
      return "functional";
    case RenderMode::Combined:
      return "combined";
  }
  return "?";
}

}  // namespace boldray
