#include "render/render_queue.h"

#include <future>

#include <opencv2/core.hpp>

#include "indexer/core/check_option.h"

namespace textile::render {

void RenderQueueOptions::Check() const {
  CheckOption(workers >= 1, "RenderQueueOptions", "workers", workers, "at least 1");
  CheckOption(capacity >= 1, "RenderQueueOptions", "capacity", capacity, "at least 1");
}

namespace {

double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct WorkerStart {
  std::string error, device;
  bool software = false;
};

}  // namespace

struct RenderQueue::Job {
  RenderTask task;
  std::promise<RenderResult> promise;
  std::atomic<bool> abandoned{false};
  Clock::time_point enqueued = Clock::now();
};

RenderQueue::RenderQueue(const RenderQueueOptions& options) : options_(options) {
  std::vector<std::future<WorkerStart>> starts;
  for (int i = 0; i < std::max(options_.workers, 1); ++i) {
    auto start = std::make_shared<std::promise<WorkerStart>>();
    starts.push_back(start->get_future());
    workers_.emplace_back([this, start] {
      std::unique_ptr<EglContext> context;
      std::unique_ptr<Renderer> renderer;
      try {
        context = std::make_unique<EglContext>(options_.platform);
        renderer = std::make_unique<Renderer>();
      } catch (const std::exception& e) {
        start->set_value({e.what(), "", false});
        return;
      }
      start->set_value({"", context->description(), context->software()});
      Work(renderer.get());
    });
  }
  for (auto& start : starts) {
    const WorkerStart s = start.get();
    if (!s.error.empty()) {
      unavailable_ = s.error;
    } else if (device_.empty()) {
      device_ = s.device;
      software_ = s.software;
    }
  }
  if (!unavailable_.empty()) Shutdown();
}

RenderQueue::~RenderQueue() { Shutdown(); }

void RenderQueue::Shutdown() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& worker : workers_)
    if (worker.joinable()) worker.join();
}

RenderQueue::Stats RenderQueue::stats() const { return {completed_, abandoned_, refused_}; }

RenderResult RenderQueue::Run(RenderTask task, const std::function<bool()>& cancelled) {
  if (!available()) throw EglUnavailable(unavailable_);
  auto job = std::make_shared<Job>();
  const Clock::time_point deadline = task.deadline;
  job->task = std::move(task);
  std::future<RenderResult> result = job->promise.get_future();
  {
    std::lock_guard lock(mutex_);
    if (stopping_) throw QueueFull("the render worker is shutting down");
    const int in_flight = static_cast<int>(jobs_.size()) + active_;
    if (in_flight >= options_.capacity) {
      ++refused_;
      throw QueueFull("render queue full: " + std::to_string(in_flight) +
                      " renders waiting or running (capacity " + std::to_string(options_.capacity) + ")");
    }
    jobs_.push_back(job);
  }
  wake_.notify_one();
  for (;;) {
    const Clock::time_point now = Clock::now();
    if (result.wait_until(std::min(deadline, now + std::chrono::milliseconds(20))) == std::future_status::ready)
      return result.get();
    const bool gone = cancelled && cancelled();
    if (Clock::now() >= deadline || gone) {
      job->abandoned = true;
      throw RenderAbandoned(std::string(gone ? "the caller cancelled" : "the deadline passed") + " after " +
                            std::to_string(static_cast<int>(MsBetween(job->enqueued, Clock::now()))) +
                            " ms; the render was abandoned");
    }
  }
}

void RenderQueue::Work(Renderer* renderer) {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (jobs_.empty()) return;  // stopping, and everything queued is done
      job = jobs_.front();
      jobs_.pop_front();
      ++active_;
    }
    const Clock::time_point started = Clock::now();
    auto checkpoint = [&] {
      if (job->abandoned || Clock::now() >= job->task.deadline)
        throw RenderAbandoned("render abandoned: deadline passed");
    };
    try {
      checkpoint();
      RenderResult result;
      result.queue_ms = MsBetween(job->enqueued, started);
      std::vector<cv::Mat> images;
      for (const auto& [scene, maps] : job->task.panels) {
        RenderOutput out = renderer->Render(scene, *maps, checkpoint);
        result.triangles += out.triangles;
        result.segments += out.segments;
        result.timings.upload_ms += out.timings.upload_ms;
        result.timings.geometry_ms += out.timings.geometry_ms;
        result.timings.shadow_ms += out.timings.shadow_ms;
        result.timings.draw_ms += out.timings.draw_ms;
        result.timings.readback_ms += out.timings.readback_ms;
        images.push_back(out.rgba);
      }
      if (images.size() == 1) {
        result.rgba = images[0];
      } else {
        cv::hconcat(images, result.rgba);
      }
      ++completed_;
      job->promise.set_value(std::move(result));
    } catch (const RenderAbandoned&) {
      ++abandoned_;
      job->promise.set_exception(std::current_exception());
    } catch (...) {
      job->promise.set_exception(std::current_exception());
    }
    std::lock_guard lock(mutex_);
    --active_;
  }
}

}  // namespace textile::render
