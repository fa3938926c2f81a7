#pragma once
// The shader sources of shaders/*.glsl, embedded at build time (cmake/embed_text.cmake).

namespace boldray::gl::shaders {
extern const char k_prelude_gl450[];  // #version 450 core
extern const char k_prelude_es300[];  // #version 300 es (WebGL2)
extern const char k_fullscreen_vert[];
extern const char k_raycast_frag[];
}  // namespace boldray::gl::shaders
