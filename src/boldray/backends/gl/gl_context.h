#pragma once
// OpenGL contexts for the GPU backend. Headless (render, demo, bench, Python, tests): an EGL
// context of our own with no display — EGL's device platform on NVIDIA and other drivers that
// enumerate devices, else Mesa's surfaceless platform (llvmpipe in CI). In a window (the
// viewer): the caller's current context.

#include <memory>
#include <string>

namespace boldray::gl {

/// What the context in use reports.
struct GlInfo {
  std::string vendor, renderer, version;
  /// "GL vendor / renderer / version", for `info --gpu` and the bench header.
  std::string summary() const { return vendor + " / " + renderer + " / " + version; }
  /// True for a software rasterizer (llvmpipe, softpipe, SwiftShader): correct, not fast.
  bool isSoftware() const;
};

/// A headless OpenGL 4.5 core context, made current only while a ContextScope holds it.
class HeadlessContext {
 public:
  /// Makes the context; throws Error naming what failed (no EGL, no platform, no 4.5 core).
  static std::unique_ptr<HeadlessContext> make();
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  /// Which EGL platform gave the context ("device", "surfaceless").
  const std::string& platform() const { return platform_; }

 private:
  friend class ContextScope;
  HeadlessContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string platform_;
};

/// Makes `context` current on this thread for the scope's life and then restores whatever was
/// current before (a window's context, or none). Null: the caller's context stays current.
class ContextScope {
 public:
  explicit ContextScope(const HeadlessContext* context);
  ~ContextScope();
  ContextScope(const ContextScope&) = delete;
  ContextScope& operator=(const ContextScope&) = delete;

 private:
  const HeadlessContext* context_;
  void* previousDisplay_ = nullptr;
  void* previousDraw_ = nullptr;
  void* previousRead_ = nullptr;
  void* previousContext_ = nullptr;
};

/// Vendor, renderer and version of the context current on this thread.
GlInfo currentGlInfo();

/// Why this machine has no GPU to render on (empty when EGL lists a hardware device): cheap, it
/// makes no context (Mesa's software device says so in its extensions).
std::string whyNoHardwareGpu();

/// Makes a headless context and reports it (for `info --gpu`); throws Error when none can be made.
GlInfo headlessGlInfo();

}  // namespace boldray::gl
