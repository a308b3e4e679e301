#pragma once

#include <functional>

#include "proto/textile/v1/render.pb.h"
#include "render/map_source.h"
#include "render/render_cache.h"
#include "render/render_queue.h"
#include "render/render_request.h"

namespace textile::render {

struct PreviewerOptions {
  RequestLimits limits;
  size_t cache_bytes = 256u << 20;
  int png_compression = 1;  // zlib level: PNG encoding is on every uncached request's path
  int samples = 0;          // multisampling; 0: 1 on a software rasteriser, 4 on a GPU

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

// What one Render or RenderSideBySide call does, without gRPC (the service and textile-render
// share it): validate the request, load the maps, answer from the render cache or render on the
// queue, encode the PNG, report triangles and timings.
class Previewer {
 public:
  Previewer(MapSource& maps, RenderQueue& queue, const PreviewerOptions& options = {});

  // Throws InvalidRequest, SampleNotFound, EglUnavailable, QueueFull, RenderAbandoned, or
  // std::runtime_error (unreadable maps, a renderer failure).
  v1::RenderResponse Render(const v1::RenderRequest& request, Clock::time_point deadline,
                            const std::function<bool()>& cancelled = {});
  v1::RenderResponse RenderSideBySide(const v1::SideBySideRequest& request, Clock::time_point deadline,
                                      const std::function<bool()>& cancelled = {});

  RenderCache& cache() { return cache_; }
  RenderQueue& queue() { return queue_; }

 private:
  v1::RenderResponse RenderPanels(const std::vector<v1::RenderRequest>& panels, Clock::time_point deadline,
                                  const std::function<bool()>& cancelled);
  MapSource& maps_;
  RenderQueue& queue_;
  PreviewerOptions options_;
  RenderCache cache_;
};

}  // namespace textile::render
