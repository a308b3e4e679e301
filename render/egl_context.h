#pragma once

#include <stdexcept>
#include <string>

#include "indexer/core/enum_names.h"

namespace textile::render {

// No EGL display could give an OpenGL 3.3 core context; what() lists every platform tried and
// why it failed. The service answers UNAVAILABLE with it.
class EglUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class EglPlatform {
  kAuto,         // a hardware EGL device when one works, else Mesa's surfaceless platform
  kDevice,       // EGL_EXT_device_enumeration + EGL_EXT_platform_device only
  kSurfaceless,  // EGL_MESA_platform_surfaceless only (llvmpipe without a GPU)
};
inline constexpr auto kEglPlatformNames = MakeEnumNames<EglPlatform>(
    "EGL platform",
    {{EglPlatform::kAuto, "auto"}, {EglPlatform::kDevice, "device"}, {EglPlatform::kSurfaceless, "surfaceless"}});

// A headless OpenGL 3.3+ core context (docs/design.md, "Stack"): no window, no EGL config
// (EGL_KHR_no_config_context), no surface (EGL_KHR_surfaceless_context); rendering goes into
// FBOs. One per thread: the constructor makes it current on the calling thread, and it must be
// used and destroyed there. The EGL display is shared by the process and never terminated.
class EglContext {
 public:
  explicit EglContext(EglPlatform platform = EglPlatform::kAuto);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void MakeCurrent();
  // "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6, EGL surfaceless".
  const std::string& description() const { return description_; }
  // True for Mesa's software rasteriser (llvmpipe / softpipe).
  bool software() const { return software_; }

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string description_;
  bool software_ = false;
};

}  // namespace textile::render
