#pragma once
// GL object lifetimes and the shader program: sources joined from the embedded files, compiled
// and linked with the driver's log in the error, uniform locations looked up once.

#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "boldray/backends/gl/gl_api.h"

namespace boldray::gl {

/// An owned GL name, deleted with `Delete` (the context must be current, as for every GL call).
template <void (*Delete)(GLuint)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  GLuint get() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

void deleteTexture(GLuint id);
void deleteFramebuffer(GLuint id);
void deleteVertexArray(GLuint id);
void deleteProgram(GLuint id);
using Texture = Handle<deleteTexture>;
using Framebuffer = Handle<deleteFramebuffer>;
using VertexArray = Handle<deleteVertexArray>;

/// The ray-casting program (fullscreen.vert + raycast.frag) for the desktop profile, with
/// `defines` ("NAME" each) ahead of the bodies.
class Program {
 public:
  explicit Program(const std::vector<std::string>& defines);
  GLuint id() const { return program_.get(); }
  /// Location of uniform `name` (−1 when the compiler dropped it as unused).
  GLint uniform(const char* name);

 private:
  Handle<deleteProgram> program_;
  std::unordered_map<std::string, GLint> locations_;
};

/// Throws Error naming `what` when the GL error flag is set.
void checkGlError(const char* what);

}  // namespace boldray::gl
