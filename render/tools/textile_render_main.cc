// textile-render: one preview from the command line (docs/render.md).
//   textile-render (--maps DIR | --db DIR --id ID | --server HOST:PORT --id ID) --out FILE.png
//       [--geometry plane|sheet|cylinder|sphere|torus|teapot] [--camera orbit:AZ,EL,DIST | --camera top]
//       [--light dir:X,Y,Z[,R,G,B] | --light point:X,Y,Z[,R,G,B]]... [--mode MODE] [--specular]
//       [--tiling N] [--size WxH] [--linear]
//       [--tls | --tls-ca FILE] [--tls-cert FILE --tls-key FILE] [--token-file FILE]   (with --server)
// Side by side: --match-id ID (or --match-maps DIR) --rotation DEG renders the match beside the
// sample, turned by DEG.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <grpcpp/grpcpp.h>

#include "indexer/serving/channel_credentials.h"
#include "indexer/tools/image_limit_flags.h"
#include "indexer/store/feature_store.h"
#include "proto/textile/v1/render.grpc.pb.h"
#include "render/egl_context.h"
#include "render/geometry.h"
#include "render/map_source.h"
#include "render/previewer.h"
#include "render/render_queue.h"
#include "render/request_text.h"
#include "render/scene.h"

using namespace textile;
namespace fs = std::filesystem;

namespace {

// Exit statuses: 0 written, 1 the render failed, 2 bad arguments or request.
int Fail(const std::string& message, int status) {
  std::cerr << "textile-render: " << message << "\n";
  return status;
}

// What to render and where, from the command line.
struct RenderOptions {
  std::string maps_dir, db, server, id, out, geometry, camera, mode, size, background, match_id,
      match_maps, egl = "auto";
  std::vector<std::string> lights;
  double tiling = 1, fov = 0, ambient = 0, relief_scale = 1, rotation = 0, timeout_s = 0;
  int max_steps = 0, binary_steps = 0;
  bool specular = false, linear = false;
  serving::ClientSecurityOptions security;

  // Empty when the sources given go together; otherwise what is wrong, naming the flags.
  std::string Check() const {
    if (maps_dir.empty() && db.empty() && server.empty())
      return "give one of --maps DIR, --db DIR --id ID, --server HOST:PORT --id ID";
    if (maps_dir.empty() && id.empty()) return "--id is needed with --db and --server";
    if (!maps_dir.empty() && !match_id.empty()) return "with --maps the match is --match-maps DIR";
    if (maps_dir.empty() && !match_maps.empty()) return "--match-maps goes with --maps";
    return "";
  }
  bool side_by_side() const { return !match_id.empty() || !match_maps.empty(); }
};

void AddFlags(CLI::App& app, RenderOptions* o) {
  auto* maps_option = app.add_option("--maps", o->maps_dir, "a textile-reconstruct output directory");
  auto* db_option = app.add_option("--db", o->db, "feature store directory");
  auto* server_option = app.add_option("--server", o->server, "a textile-render-server HOST:PORT");
  maps_option->excludes(db_option)->excludes(server_option);
  db_option->excludes(server_option);
  app.add_option("--id", o->id, "sample id (with --db or --server)");
  app.add_option("--out", o->out, "output PNG")->required();
  app.add_option("--geometry", o->geometry,
                 render::kGeometryNames.Joined("|") + " (default teapot; plane with --camera top)");
  app.add_option("--camera", o->camera, "orbit:AZ,EL,DIST (degrees, degrees, units) or top");
  app.add_option("--fov", o->fov, "vertical field of view in degrees (default 40)");
  app.add_option("--light", o->lights, "dir:X,Y,Z[,R,G,B] or point:X,Y,Z[,R,G,B] (repeatable; default dir:-1,-1,2)");
  app.add_option("--mode", o->mode, render::kShadingModeNames.Joined("|") + " (default relief-shadow)");
  app.add_flag("--specular", o->specular, "add Phong's specular term (k_s from the gloss map)");
  app.add_option("--tiling", o->tiling, "repeats of the sample across the plane's side")->capture_default_str();
  app.add_option("--size", o->size, "WxH (default 512x512; with --camera top the map's size times --tiling)");
  app.add_flag("--linear", o->linear, "linear intensities (no sRGB display encoding)");
  app.add_option("--background", o->background, "R,G,B[,A] in [0, 1] (default 0.5,0.5,0.5)");
  app.add_option("--ambient", o->ambient, "ambient term as a fraction of the albedo")->capture_default_str();
  app.add_option("--relief-scale", o->relief_scale, "multiplies the stored height (1: true scale)")->capture_default_str();
  app.add_option("--rotation", o->rotation, "turns the sample (with --match-*: the match) counter-clockwise, degrees");
  app.add_option("--max-steps", o->max_steps, "relief mapping's most linear-search steps (0: default)");
  app.add_option("--binary-steps", o->binary_steps, "relief mapping's bisections (0: default)");
  app.add_option("--match-id", o->match_id, "side by side: the match's sample id (with --db or --server)");
  app.add_option("--match-maps", o->match_maps, "side by side: the match's textile-reconstruct directory (with --maps)");
  app.add_option("--timeout", o->timeout_s, "give up after this many seconds (0: never)");
  app.add_option("--egl", o->egl, "EGL platform (local renders)")->check(CLI::IsMember(render::kEglPlatformNames.Names()))
      ->capture_default_str();
  serving::AddClientSecurityFlags(app, &o->security);
  tools::AddImageLimitFlags(app);  // --maps: the surface directory's files
}

// The view the flags describe; throws std::invalid_argument on a bad value.
v1::RenderRequest MakeRequest(const RenderOptions& o) {
  v1::RenderRequest request;
  request.set_sample_id(o.maps_dir.empty() ? o.id : o.maps_dir);
  request.set_geometry(o.geometry);
  request.set_mode(o.mode);
  if (!o.camera.empty()) render::ParseCamera(o.camera, request.mutable_camera());
  if (o.fov > 0) request.mutable_camera()->set_fov_deg(o.fov);
  for (const std::string& light : o.lights) *request.add_lights() = render::ParseLight(light);
  request.set_specular(o.specular);
  request.set_tiling(o.tiling);
  if (!o.size.empty()) {
    int w = 0, h = 0;
    render::ParseSize(o.size, &w, &h);
    request.set_width(w);
    request.set_height(h);
  }
  request.set_linear(o.linear);
  if (!o.background.empty()) *request.mutable_background() = render::ParseBackground(o.background);
  request.set_ambient(o.ambient);
  request.set_relief_scale(o.relief_scale);
  request.set_max_linear_steps(o.max_steps);
  request.set_binary_steps(o.binary_steps);
  if (!o.side_by_side()) request.set_rotation_deg(o.rotation);
  return request;
}

// The render by a textile-render-server; 0, or the exit status of its failure.
int RenderOnServer(const RenderOptions& o, const v1::RenderRequest& request,
                   const v1::SideBySideRequest& pair, v1::RenderResponse* response) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  std::unique_ptr<v1::RenderService::Stub> stub;
  try {
    stub = v1::RenderService::NewStub(serving::CreateChannel(o.server, o.security, args));
  } catch (const std::invalid_argument& e) {
    return Fail(e.what(), 2);
  }
  grpc::ClientContext context;
  if (o.timeout_s > 0)
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000)));
  const grpc::Status status = o.side_by_side() ? stub->RenderSideBySide(&context, pair, response)
                                               : stub->Render(&context, request, response);
  if (!status.ok()) {
    const bool bad_request = status.error_code() == grpc::StatusCode::INVALID_ARGUMENT ||
                             status.error_code() == grpc::StatusCode::NOT_FOUND;
    return Fail(o.server + ": " + std::to_string(status.error_code()) + " " + status.error_message(),
                bad_request ? 2 : 1);
  }
  return 0;
}

// The render in this process, from a store or from directories; 0, or the exit status of its
// failure.
int RenderLocally(const RenderOptions& o, const v1::RenderRequest& request,
                  const v1::SideBySideRequest& pair, v1::RenderResponse* response) {
  try {  // refuse a bad request before opening a store or an EGL context
    for (const v1::RenderRequest& r : {request, pair.view()})
      if (!r.sample_id().empty()) render::SceneFromRequest(r, render::RequestLimits{});
  } catch (const render::InvalidRequest& e) {
    return Fail(e.what(), 2);
  }
  std::unique_ptr<store::FeatureStore> store;
  std::unique_ptr<render::MapSource> source;
  try {
    if (!o.db.empty()) {
      store::StoreOptions options;
      options.read_only = true;
      options.create_if_missing = false;
      store = store::FeatureStore::Open(o.db, options);
      source = std::make_unique<render::StoreMapSource>(*store);
    } else {
      source = std::make_unique<render::DirectoryMapSource>();
    }
    render::RenderQueueOptions queue_options;
    queue_options.platform = render::kEglPlatformNames.Parse(o.egl);
    render::RenderQueue queue(queue_options);
    render::Previewer previewer(*source, queue);
    const auto deadline = o.timeout_s > 0 ? render::Clock::now() + std::chrono::milliseconds(
                                                                       static_cast<int64_t>(o.timeout_s * 1000))
                                          : render::Clock::time_point::max();
    *response = o.side_by_side() ? previewer.RenderSideBySide(pair, deadline)
                                 : previewer.Render(request, deadline);
  } catch (const render::InvalidRequest& e) {
    return Fail(e.what(), 2);
  } catch (const render::SampleNotFound& e) {
    return Fail(e.what(), 2);
  } catch (const std::exception& e) {
    return Fail(e.what(), 1);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"textile-render: a relit preview of a sample as PNG (docs/render.md)"};
  RenderOptions o;
  AddFlags(app, &o);
  CLI11_PARSE(app, argc, argv);
  if (const std::string bad = o.Check(); !bad.empty()) return Fail(bad, 2);

  v1::RenderRequest request;
  try {
    request = MakeRequest(o);
  } catch (const std::invalid_argument& e) {
    return Fail(e.what(), 2);
  }
  v1::SideBySideRequest pair;
  if (o.side_by_side()) {
    *pair.mutable_view() = request;
    pair.set_match_id(o.match_maps.empty() ? o.match_id : o.match_maps);
    pair.set_rotation_deg(o.rotation);
  }

  v1::RenderResponse response;
  const auto start = std::chrono::steady_clock::now();
  if (const int status = o.server.empty() ? RenderLocally(o, request, pair, &response)
                                          : RenderOnServer(o, request, pair, &response))
    return status;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::ofstream file(o.out, std::ios::binary);
  file.write(response.png().data(), static_cast<std::streamsize>(response.png().size()));
  if (!file.good()) return Fail("cannot write " + o.out, 1);
  std::printf("wrote %s: %dx%d, %lld triangles, render %.1f ms (draw %.1f, shadow %.1f), %.1f ms in all%s; %s\n",
              o.out.c_str(), response.width(), response.height(),
              static_cast<long long>(response.triangles()), response.timings().total_ms(),
              response.timings().draw_ms(), response.timings().shadow_ms(), ms,
              response.cached() ? " (cached)" : "", response.device().c_str());
  return 0;
}
