#include "render/egl_context.h"

#include <mutex>
#include <vector>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

namespace textile::render {
namespace {

std::string EglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(error);
  }
}

bool HasExtension(const char* list, const std::string& name) {
  if (list == nullptr) return false;
  const std::string all = std::string(" ") + list + " ";
  return all.find(" " + name + " ") != std::string::npos;
}

const EGLint kContextAttributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3,
                                    EGL_CONTEXT_MINOR_VERSION, 3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};

// The process's display: chosen and initialised once (EGL displays are per process; terminating
// one would destroy every thread's context).
struct Display {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;  // "EGL device" | "EGL surfaceless"
  std::string failures;  // why the others were not used
};

// Initialises `display` and checks it can make a 3.3 core context; on failure appends why.
bool TryDisplay(EGLDisplay display, const std::string& what, std::string* failures) {
  if (display == EGL_NO_DISPLAY) {
    *failures += what + ": no display (" + EglErrorName(eglGetError()) + "); ";
    return false;
  }
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    *failures += what + ": eglInitialize failed (" + EglErrorName(eglGetError()) + "); ";
    return false;
  }
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  for (const char* needed : {"EGL_KHR_no_config_context", "EGL_KHR_surfaceless_context"}) {
    if (!HasExtension(extensions, needed)) {
      *failures += what + ": lacks " + std::string(needed) + "; ";
      eglTerminate(display);
      return false;
    }
  }
  // A display can initialise and still lack desktop OpenGL (a GLES-only driver): try a context.
  EGLContext context = EGL_NO_CONTEXT;
  if (eglBindAPI(EGL_OPENGL_API))
    context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, kContextAttributes);
  if (context == EGL_NO_CONTEXT) {
    *failures += what + ": no OpenGL 3.3 core context (" + EglErrorName(eglGetError()) + "); ";
    eglTerminate(display);
    return false;
  }
  eglDestroyContext(display, context);
  return true;
}

Display OpenDisplay(EglPlatform platform) {
  Display result;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (client == nullptr || get_platform_display == nullptr ||
      !HasExtension(client, "EGL_EXT_platform_base")) {
    result.failures = "EGL client lacks EGL_EXT_platform_base (no EGL vendor library?); ";
    return result;
  }
  if (platform != EglPlatform::kSurfaceless) {
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    if (!HasExtension(client, "EGL_EXT_device_enumeration") ||
        !HasExtension(client, "EGL_EXT_platform_device") || query_devices == nullptr) {
      result.failures += "EGL device: EGL_EXT_device_enumeration/platform_device missing; ";
    } else {
      EGLint count = 0;
      std::vector<EGLDeviceEXT> devices(16);
      query_devices(static_cast<EGLint>(devices.size()), devices.data(), &count);
      int hardware = 0;
      for (EGLint i = 0; i < count; ++i) {
        const char* device_extensions = query_device_string(devices[i], EGL_EXTENSIONS);
        // Mesa lists its software rasteriser as a device too; the surfaceless platform below
        // gives the same llvmpipe, so only hardware devices are tried here.
        if (HasExtension(device_extensions, "EGL_MESA_device_software")) continue;
        ++hardware;
        const std::string what = "EGL device " + std::to_string(i);
        EGLDisplay display = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (TryDisplay(display, what, &result.failures)) {
          result.display = display;
          result.platform = "EGL device " + std::to_string(i);
          return result;
        }
      }
      if (hardware == 0) result.failures += "EGL device: no hardware device among " +
                                            std::to_string(count) + "; ";
    }
  }
  if (platform != EglPlatform::kDevice) {
    if (!HasExtension(client, "EGL_MESA_platform_surfaceless")) {
      result.failures += "EGL surfaceless: EGL_MESA_platform_surfaceless missing; ";
    } else {
      EGLDisplay display =
          get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (TryDisplay(display, "EGL surfaceless", &result.failures)) {
        result.display = display;
        result.platform = "EGL surfaceless";
      }
    }
  }
  return result;
}

const Display& SharedDisplay(EglPlatform platform) {
  // One display per platform choice, opened on first use.
  static std::mutex mutex;
  static Display displays[3];
  static bool opened[3] = {false, false, false};
  std::lock_guard lock(mutex);
  const int index = static_cast<int>(platform);
  if (!opened[index]) {
    displays[index] = OpenDisplay(platform);
    opened[index] = true;
  }
  return displays[index];
}

}  // namespace

EglContext::EglContext(EglPlatform platform) {
  const Display& shared = SharedDisplay(platform);
  if (shared.display == EGL_NO_DISPLAY) {
    std::string failures = shared.failures;
    while (!failures.empty() && (failures.back() == ' ' || failures.back() == ';')) failures.pop_back();
    throw EglUnavailable("no EGL display gives OpenGL: " + failures);
  }
  display_ = shared.display;
  if (!eglBindAPI(EGL_OPENGL_API))
    throw EglUnavailable(shared.platform + ": eglBindAPI(EGL_OPENGL_API) failed (" +
                         EglErrorName(eglGetError()) + ")");
  context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, kContextAttributes);
  if (context_ == EGL_NO_CONTEXT)
    throw EglUnavailable(shared.platform + ": no OpenGL 3.3 core context (" +
                         EglErrorName(eglGetError()) + ")");
  MakeCurrent();
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const std::string renderer_name = renderer ? renderer : "unknown renderer";
  description_ = renderer_name + ", OpenGL " + (version ? version : "?") + ", " + shared.platform;
  software_ = renderer_name.find("llvmpipe") != std::string::npos ||
              renderer_name.find("softpipe") != std::string::npos;
}

EglContext::~EglContext() {
  if (context_ != nullptr) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
}

void EglContext::MakeCurrent() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    throw EglUnavailable("eglMakeCurrent failed (" + EglErrorName(eglGetError()) + ")");
}

}  // namespace textile::render
