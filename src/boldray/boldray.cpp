#include "boldray/boldray.h"

namespace boldray {

const char* version() {
  return BOLDRAY_VERSION;
}

}  // namespace boldray
