#pragma once
// The OpenGL 4.5 core API: prototypes from Khronos' glcorearb.h, resolved by libglvnd's
// libOpenGL, which dispatches every call to the context current on the thread (EGL or GLX), so
// no loader of our own is needed.

// In the web build: OpenGL ES 3.0, which Emscripten maps onto WebGL2.

#ifdef __EMSCRIPTEN__
#include <GLES3/gl3.h>
#else
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
#endif
