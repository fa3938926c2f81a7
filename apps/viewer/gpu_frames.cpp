#include "gpu_frames.h"

#include "boldray/backends/gl/gl_api.h"

namespace boldray::viewer {

GpuFrames::~GpuFrames() {
  for (Target& t : targets_) {
    if (t.framebuffer) glDeleteFramebuffers(1, &t.framebuffer);
    if (t.texture) glDeleteTextures(1, &t.texture);
  }
}

unsigned GpuFrames::draw(Renderer& renderer, const OrbitCamera& camera, const RenderParams& params,
                         int width, int height, unsigned busyA, unsigned busyB) {
  Target* free = nullptr;
  for (Target& t : targets_)
    if (!t.texture || (t.texture != busyA && t.texture != busyB)) {
      free = &t;
      break;
    }
  Target& t = *free;  // three targets, at most two busy
  if (t.width != width || t.height != height) {
    if (t.framebuffer) glDeleteFramebuffers(1, &t.framebuffer);
    if (t.texture) glDeleteTextures(1, &t.texture);
    glGenTextures(1, &t.texture);
    glBindTexture(GL_TEXTURE_2D, t.texture);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, width, height);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glGenFramebuffers(1, &t.framebuffer);
    glBindFramebuffer(GL_FRAMEBUFFER, t.framebuffer);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.texture, 0);
    t.width = width;
    t.height = height;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, t.framebuffer);
  // Opaque, as the CPU frames the window shows: the ray caster writes colour, alpha stays 1.
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);
  GpuTarget target{t.framebuffer, width, height};
  renderer.render(camera, params, target);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glFinish();  // the window's context may show it as soon as it is handed over
  return t.texture;
}

}  // namespace boldray::viewer
