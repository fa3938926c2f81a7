#include "boldray/figure/font_caches.h"

#include <cairo.h>
#include <fontconfig/fontconfig.h>

namespace boldray::figure {
namespace {

struct FontCaches {
  ~FontCaches() {
    cairo_debug_reset_static_data();
    FcFini();
  }
};

}  // namespace

void keepFontCaches() {
  static FontCaches caches;  // made before the first text, so destroyed after the last
}

}  // namespace boldray::figure
