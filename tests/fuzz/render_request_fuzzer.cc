// The render service's request validation (render::SceneFromRequest, render::ResolveSize): a
// textile.v1.RenderRequest as it arrives on the wire; refusals are InvalidRequest (gRPC
// INVALID_ARGUMENT), and what passes stays inside the limits.
#include "render/render_request.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  textile::v1::RenderRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;  // gRPC refuses it first
  static const textile::render::RequestLimits limits;
  static const textile::render::SampleMaps maps = [] {
    textile::render::SampleMaps m;
    m.id = "fuzz";
    m.albedo = cv::Mat(8, 8, CV_8UC4, cv::Scalar(128, 128, 128, 255));
    m.normalmap = cv::Mat(8, 8, CV_8UC4, cv::Scalar(128, 128, 255, 128));
    return m;
  }();
  try {
    textile::render::Scene scene = textile::render::SceneFromRequest(request, limits);
    textile::render::ResolveSize(request, maps, limits, &scene);
    if (scene.width < 1 || scene.height < 1 || scene.width > limits.max_width ||
        scene.height > limits.max_height)
      __builtin_trap();
  } catch (const textile::render::InvalidRequest&) {
  }
  return 0;
}
