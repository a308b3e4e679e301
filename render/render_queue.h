#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "render/egl_context.h"
#include "render/renderer.h"

namespace textile::render {

// The queue is full (gRPC RESOURCE_EXHAUSTED).
class QueueFull : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The render passed its deadline or its caller went away, and was dropped (DEADLINE_EXCEEDED).
class RenderAbandoned : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Clock = std::chrono::steady_clock;

// Panels rendered one after the other and put side by side (a single panel for Render).
struct RenderTask {
  std::vector<std::pair<Scene, std::shared_ptr<const SampleMaps>>> panels;
  Clock::time_point deadline = Clock::time_point::max();
};

struct RenderResult {
  cv::Mat rgba;  // the panels side by side
  int64_t triangles = 0;
  int segments = 0;
  RenderTimings timings;  // summed over the panels
  double queue_ms = 0;
};

struct RenderQueueOptions {
  int workers = 1;    // render threads, each with its own EGL context (llvmpipe itself uses every core)
  int capacity = 16;  // tasks waiting or running; more are refused
  EglPlatform platform = EglPlatform::kAuto;

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

// Bounded concurrency for the renderers: a fixed set of worker threads, each owning an EGL
// context and a Renderer, takes tasks from a bounded queue. A task whose deadline has passed is
// dropped before it starts and abandoned between passes once it runs.
class RenderQueue {
 public:
  explicit RenderQueue(const RenderQueueOptions& options);
  ~RenderQueue();  // Shutdown()
  RenderQueue(const RenderQueue&) = delete;
  RenderQueue& operator=(const RenderQueue&) = delete;

  // False when no worker could create an EGL context; unavailable_reason() says why.
  bool available() const { return unavailable_.empty(); }
  const std::string& unavailable_reason() const { return unavailable_; }
  const std::string& device() const { return device_; }
  bool software() const { return software_; }

  // Renders the task on a worker and waits for it. `cancelled` is polled while waiting (a gRPC
  // call whose client has gone). Throws EglUnavailable, QueueFull, RenderAbandoned, or the
  // renderer's std::runtime_error.
  RenderResult Run(RenderTask task, const std::function<bool()>& cancelled = {});

  // Finishes the tasks already queued, then stops the workers (new tasks are refused).
  void Shutdown();

  struct Stats {
    size_t completed = 0, abandoned = 0, refused = 0;
  };
  Stats stats() const;

 private:
  struct Job;
  void Work(Renderer* renderer);

  RenderQueueOptions options_;
  std::string unavailable_, device_;
  bool software_ = false;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<Job>> jobs_;
  int active_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
  std::atomic<size_t> completed_{0}, abandoned_{0}, refused_{0};
};

}  // namespace textile::render
