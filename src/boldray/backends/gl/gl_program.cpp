#include "boldray/backends/gl/gl_program.h"

#include <algorithm>
#include <vector>

#include "boldray/backends/gl/shaders.h"
#include "boldray/util/error.h"

namespace boldray::gl {

void deleteTexture(GLuint id) {
  glDeleteTextures(1, &id);
}
void deleteFramebuffer(GLuint id) {
  glDeleteFramebuffers(1, &id);
}
void deleteVertexArray(GLuint id) {
  glDeleteVertexArrays(1, &id);
}
void deleteProgram(GLuint id) {
  glDeleteProgram(id);
}

namespace {

GLuint compile(GLenum stage, const std::string& source, const char* file) {
  const GLuint shader = glCreateShader(stage);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    glDeleteShader(shader);
    throw Error(std::string("--renderer gpu: the GL driver rejects shader ") + file + ": " + log);
  }
  return shader;
}

}  // namespace

Program::Program(const std::vector<std::string>& defines) {
#ifdef __EMSCRIPTEN__
  std::string head = shaders::k_prelude_es300;  // WebGL2
#else
  std::string head = shaders::k_prelude_gl450;
#endif
  for (const std::string& d : defines) head += "#define " + d + "\n";
  const GLuint vertex =
      compile(GL_VERTEX_SHADER, head + shaders::k_fullscreen_vert, "fullscreen.vert.glsl");
  const GLuint fragment =
      compile(GL_FRAGMENT_SHADER, head + shaders::k_raycast_frag, "raycast.frag.glsl");
  program_ = Handle<deleteProgram>(glCreateProgram());
  glAttachShader(program_.get(), vertex);
  glAttachShader(program_.get(), fragment);
  glLinkProgram(program_.get());
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint ok = 0;
  glGetProgramiv(program_.get(), GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetProgramiv(program_.get(), GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program_.get(), length, nullptr, log.data());
    throw Error("--renderer gpu: the GL driver cannot link the ray caster: " + log);
  }
}

GLint Program::uniform(const char* name) {
  const auto found = locations_.find(name);
  if (found != locations_.end()) return found->second;
  const GLint location = glGetUniformLocation(program_.get(), name);
  locations_.emplace(name, location);
  return location;
}

void checkGlError(const char* what) {
  const GLenum code = glGetError();
  if (code == GL_NO_ERROR) return;
  if (code == GL_OUT_OF_MEMORY)
    throw Error(std::string("--renderer gpu: the GPU has no memory left for ") + what);
  throw Error(std::string("--renderer gpu: OpenGL error ") + std::to_string(code) + " in " + what);
}

}  // namespace boldray::gl
