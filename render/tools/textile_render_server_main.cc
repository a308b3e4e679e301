// textile-render-server: relit previews of stored samples over gRPC (textile.v1.RenderService).
//   textile-render-server --db DIR --listen HOST:PORT [--workers N] [--queue N] [--cache-mb N]
//       [--tls-cert FILE --tls-key FILE [--tls-client-ca FILE] [--token-file FILE]] [--insecure]
// Prints `listening on HOST:PORT` (port 0 picks a free one), serves grpc.health.v1 and server
// reflection, and on SIGTERM (or SIGINT) finishes the calls in flight and exits 0. Who may call
// and the limits: textile::serving (docs/operations.md, "Who may call" and "Limits").
#include <atomic>
#include <iostream>
#include <memory>
#include <mutex>

#include <CLI/CLI.hpp>

#include "indexer/serving/grpc_server.h"
#include "indexer/serving/telemetry.h"
#include "indexer/store/feature_store.h"
#include "render/map_source.h"
#include "render/previewer.h"
#include "render/render_queue.h"
#include "render/render_service.h"

using namespace textile;

namespace {

// The render cache and queue beside the request metrics (docs/operations.md, "Metrics").
void AddRenderMetrics(serving::Telemetry& telemetry, render::Previewer& previewer, render::RenderQueue& queue) {
  telemetry.AddCounter("textile_render_cache_hits_total", "Renders answered from the render cache",
                       [&previewer] { return double(previewer.cache().stats().hits); });
  telemetry.AddCounter("textile_render_cache_misses_total", "Renders not in the render cache",
                       [&previewer] { return double(previewer.cache().stats().misses); });
  telemetry.AddGauge("textile_render_cache_bytes", "PNG bytes held by the render cache",
                     [&previewer] { return double(previewer.cache().stats().bytes); });
  telemetry.AddCounter("textile_render_queue_refused_total", "Renders refused with the queue full",
                       [&queue] { return double(queue.stats().refused); });
  telemetry.AddGauge("textile_resident_bytes", "Resident memory of the process",
                     [] { return double(serving::ProcessResidentBytes()); });
}

}  // namespace

int main(int argc, char** argv) {
  // Before any thread exists, so the signal waiter alone receives SIGTERM.
  serving::BlockTerminationSignals();
  CLI::App app{"textile-render-server: relief-mapped, shadow-mapped previews of stored samples over gRPC"};
  std::string db, egl = "auto";
  serving::ServeOptions serve;
  serve.name = "textile-render-server";
  serve.listen = "127.0.0.1:50052";
  serve.max_request_bytes = 1 << 20;  // requests are small; responses carry the PNG
  serve.max_call_s = 60;
  render::RenderQueueOptions queue_options;
  render::PreviewerOptions previewer_options;
  size_t cache_mb = 256, maps_mb = 256;
  app.add_option("--db", db, "feature store directory (opened read-only)")->required();
  serving::AddServeFlags(app, &serve);
  app.add_option("--workers", queue_options.workers, "render threads, one EGL context each")
      ->check(CLI::Range(1, 64))->capture_default_str();
  app.add_option("--queue", queue_options.capacity, "renders waiting or running before RESOURCE_EXHAUSTED")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--cache-mb", cache_mb, "render cache (PNG bytes)")->capture_default_str();
  app.add_option("--maps-mb", maps_mb, "decoded maps kept in memory")->capture_default_str();
  app.add_option("--max-size", previewer_options.limits.max_width, "largest image side in pixels")
      ->check(CLI::Range(16, 16384))->capture_default_str();
  app.add_option("--msaa", previewer_options.samples, "multisampling (0: 1 on llvmpipe, 4 on a GPU)")
      ->check(CLI::IsMember({0, 1, 2, 4, 8}))->capture_default_str();
  app.add_option("--egl", egl, "EGL platform")->check(CLI::IsMember(render::kEglPlatformNames.Names()))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  previewer_options.limits.max_height = previewer_options.limits.max_width;
  previewer_options.cache_bytes = cache_mb << 20;
  queue_options.platform = render::kEglPlatformNames.Parse(egl);
  try {
    serve.Check();
    queue_options.Check();
    previewer_options.Check();
  } catch (const std::invalid_argument& e) {
    std::cerr << "textile-render-server: " << e.what() << "\n";
    return 2;
  }

  // A store that cannot be opened (missing, corrupt, unreadable) does not stop the server: it
  // reports NOT_SERVING and answers every call with the cause, as it does when reads fail later.
  std::unique_ptr<store::FeatureStore> store;
  std::unique_ptr<render::MapSource> maps;
  std::string store_error;
  try {
    store::StoreOptions options;
    options.read_only = true;
    options.create_if_missing = false;
    store = store::FeatureStore::Open(db, options);
    maps = std::make_unique<render::StoreMapSource>(*store, maps_mb << 20);
  } catch (const std::exception& e) {
    store_error = e.what();
    std::cerr << "textile-render-server: store unusable, serving NOT_SERVING: " << store_error << "\n";
    maps = std::make_unique<render::UnopenedStoreMapSource>(store_error);
  }
  render::RenderQueue queue(queue_options);
  if (queue.available()) {
    std::cerr << "textile-render-server: " << queue_options.workers << " render worker(s) on "
              << queue.device() << "\n";
  } else {
    std::cerr << "textile-render-server: no OpenGL, every render answers UNAVAILABLE: "
              << queue.unavailable_reason() << "\n";
  }
  render::Previewer previewer(*maps, queue, previewer_options);
  const std::string service_name = v1::RenderService::service_full_name();
  std::atomic<grpc::HealthCheckServiceInterface*> health{nullptr};
  std::once_flag store_broken;
  render::RenderServiceImpl service(previewer, serve.max_call_s, [&](const std::string& cause) {
    std::call_once(store_broken, [&] {
      std::cerr << "textile-render-server: store unusable, now NOT_SERVING: " << cause << "\n";
      if (auto* h = health.load()) {
        h->SetServingStatus(service_name, false);
        h->SetServingStatus(false);
      }
    });
  });

  std::unique_ptr<serving::Telemetry> telemetry;  // ends before the previewer it reads
  try {
    telemetry = std::make_unique<serving::Telemetry>(serve.telemetry);
  } catch (const std::invalid_argument& e) {
    std::cerr << "textile-render-server: " << e.what() << "\n";
    return 2;
  }
  AddRenderMetrics(*telemetry, previewer, queue);
  serve.metrics = telemetry.get();
  serve.health_services = {service_name};
  serve.serving = queue.available() && store_error.empty();
  serve.on_serving = [&](grpc::HealthCheckServiceInterface* h) { health = h; };
  const int rc = serving::ServeUntilSignal({&service}, serve);
  if (rc != 0) return rc;
  queue.Shutdown();
  const auto q = queue.stats();
  const auto c = previewer.cache().stats();
  std::cerr << "textile-render-server: stopped; " << q.completed << " renders, " << q.abandoned
            << " abandoned, " << q.refused << " refused; cache " << c.hits << " hits, " << c.misses
            << " misses\n";
  return 0;
}
