#include "render/previewer.h"

#include "indexer/core/check_option.h"
#include "render/png_encoding.h"

namespace textile::render {

void PreviewerOptions::Check() const {
  const char* o = "PreviewerOptions";
  CheckOption(limits.max_width >= 1, o, "limits.max_width", limits.max_width, "at least 1");
  CheckOption(limits.max_height >= 1, o, "limits.max_height", limits.max_height, "at least 1");
  CheckOption(png_compression >= 0 && png_compression <= 9, o, "png_compression", png_compression,
              "a zlib level, 0 to 9");
  CheckOption(samples == 0 || samples == 1 || samples == 2 || samples == 4 || samples == 8, o,
              "samples", samples, "0, 1, 2, 4 or 8");
}

namespace {

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// "render of sample 'a'" or "side-by-side render of samples 'a' and 'b'", for messages.
std::string Describe(const std::vector<v1::RenderRequest>& panels) {
  if (panels.size() == 1) return "render of sample '" + panels[0].sample_id() + "'";
  return "side-by-side render of samples '" + panels[0].sample_id() + "' and '" + panels[1].sample_id() + "'";
}

}  // namespace

Previewer::Previewer(MapSource& maps, RenderQueue& queue, const PreviewerOptions& options)
    : maps_(maps), queue_(queue), options_(options), cache_(options.cache_bytes) {}

v1::RenderResponse Previewer::Render(const v1::RenderRequest& request, Clock::time_point deadline,
                                     const std::function<bool()>& cancelled) {
  return RenderPanels({request}, deadline, cancelled);
}

v1::RenderResponse Previewer::RenderSideBySide(const v1::SideBySideRequest& request,
                                               Clock::time_point deadline,
                                               const std::function<bool()>& cancelled) {
  v1::RenderRequest query = request.view();
  query.set_rotation_deg(0);
  v1::RenderRequest match = request.view();
  match.set_sample_id(request.match_id());
  match.set_rotation_deg(request.rotation_deg());
  if (request.match_id().empty())
    throw InvalidRequest("side-by-side request for sample '" + query.sample_id() + "': match_id is empty");
  return RenderPanels({query, match}, deadline, cancelled);
}

v1::RenderResponse Previewer::RenderPanels(const std::vector<v1::RenderRequest>& requests,
                                           Clock::time_point deadline,
                                           const std::function<bool()>& cancelled) {
  const Clock::time_point start = Clock::now();
  // Validate every panel before reading any maps.
  std::vector<Scene> scenes;
  for (const auto& r : requests) scenes.push_back(SceneFromRequest(r, options_.limits));
  RenderTask task;
  task.deadline = deadline;
  std::string key;
  const Clock::time_point maps_start = Clock::now();
  for (size_t i = 0; i < requests.size(); ++i) {
    std::shared_ptr<const SampleMaps> maps = maps_.Load(requests[i].sample_id());
    Scene& scene = scenes[i];
    ResolveSize(requests[i], *maps, options_.limits, &scene);
    if (!scene.camera.top) scene.samples = options_.samples > 0 ? options_.samples : (queue_.software() ? 1 : 4);
    key += SceneKey(scene) + "#" + maps->key() + "\n";
    task.panels.emplace_back(scene, std::move(maps));
  }
  const double maps_ms = MsSince(maps_start);
  if (task.panels.size() > 1 && task.panels[0].first.height != task.panels[1].first.height)
    throw InvalidRequest("side-by-side panels differ in height (top views of maps of different sizes)");

  if (auto hit = cache_.Get(key)) {
    v1::RenderResponse response = *hit;
    response.set_cached(true);
    v1::Timings* t = response.mutable_timings();
    t->Clear();
    t->set_maps_ms(maps_ms);
    t->set_total_ms(MsSince(start));
    return response;
  }

  RenderResult result;
  try {
    result = queue_.Run(std::move(task), cancelled);
  } catch (const QueueFull& e) {
    throw QueueFull(Describe(requests) + ": " + e.what());
  } catch (const RenderAbandoned& e) {
    throw RenderAbandoned(Describe(requests) + ": " + e.what());
  }
  const Clock::time_point encode_start = Clock::now();
  auto response = std::make_shared<v1::RenderResponse>();
  response->set_png(EncodePng(result.rgba, scenes[0].background.a < 1, options_.png_compression));
  response->set_width(result.rgba.cols);
  response->set_height(result.rgba.rows);
  response->set_triangles(result.triangles);
  response->set_tessellation_segments(result.segments);
  response->set_device(queue_.device());
  v1::Timings* t = response->mutable_timings();
  t->set_queue_ms(result.queue_ms);
  t->set_maps_ms(maps_ms);
  t->set_upload_ms(result.timings.upload_ms);
  t->set_geometry_ms(result.timings.geometry_ms);
  t->set_shadow_ms(result.timings.shadow_ms);
  t->set_draw_ms(result.timings.draw_ms);
  t->set_readback_ms(result.timings.readback_ms);
  t->set_encode_ms(MsSince(encode_start));
  t->set_total_ms(MsSince(start));
  cache_.Put(key, response);
  return *response;
}

}  // namespace textile::render
