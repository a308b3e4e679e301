#include "render/egl_context.h"

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace textile::render {
namespace {

TEST(EglContext, SurfacelessMesaGivesACoreContext) {
  EglContext context(EglPlatform::kSurfaceless);
  EXPECT_NE(context.description().find("OpenGL"), std::string::npos) << context.description();
  EXPECT_NE(context.description().find("Core Profile"), std::string::npos) << context.description();
  EXPECT_NE(context.description().find("EGL surfaceless"), std::string::npos);
}

// auto takes a hardware EGL device when one works; without one (this CI machine) it falls back
// to the surfaceless platform, and asking for a device alone says why none was usable.
TEST(EglContext, DeviceWhenPresentElseSurfaceless) {
  EglContext automatic(EglPlatform::kAuto);
  bool device_works = true;
  try {
    EglContext device(EglPlatform::kDevice);
    EXPECT_NE(device.description().find("EGL device"), std::string::npos);
    EXPECT_FALSE(device.software());
  } catch (const EglUnavailable& e) {
    device_works = false;
    EXPECT_NE(std::string(e.what()).find("EGL device"), std::string::npos) << e.what();
  }
  EXPECT_NE(automatic.description().find(device_works ? "EGL device" : "EGL surfaceless"), std::string::npos)
      << automatic.description();
}

TEST(EglContext, ContextsOnSeveralThreads) {
  std::vector<std::thread> threads;
  std::atomic<int> made{0};
  for (int i = 0; i < 3; ++i)
    threads.emplace_back([&] {
      EglContext context;
      ++made;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(made, 3);
}

TEST(EglContext, PlatformNames) {
  EXPECT_EQ(kEglPlatformNames.Parse("device"), EglPlatform::kDevice);
  EXPECT_THROW(kEglPlatformNames.Parse("x11"), std::invalid_argument);
}

}  // namespace
}  // namespace textile::render
