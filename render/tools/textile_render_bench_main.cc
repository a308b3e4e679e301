// textile-render-bench: render latency through the real gRPC service (docs/benchmarks.md).
// Starts textile.v1.RenderService in process on 127.0.0.1:0 over a temporary feature store that
// holds one sample (a procedural 256 x 256 surface, or --maps DIR), then for every geometry and
// mode: one warm-up call (shader compile, texture upload, tessellation), --repeat uncached calls
// (each a new cache key: the orbit azimuth moves by 1e-3 degrees, the same work) and --cached
// calls of one request. Latency is the client's wall time per call; cpu_ms is the process's CPU
// time per uncached call (every thread: gRPC, llvmpipe's rasterisers, PNG), which other load on
// the machine does not inflate much. first_ms is the warm-up call (tessellation for the camera;
// the first call of a mode also compiles its shaders, the very first uploads the maps).
//   --steps-chart DIR: relief mapping's linear-search step count against PSNR (against the CPU
//   reference) and draw time on the plane; writes DIR/steps.csv and DIR/steps.png (gnuplot).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <grpcpp/grpcpp.h>
#include <nlohmann/json.hpp>

#include "indexer/core/gnuplot_chart.h"
#include "indexer/store/feature_store.h"
#include "indexer/io/surface_io.h"
#include "render/cpu_reference.h"
#include "render/egl_context.h"
#include "render/geometry.h"
#include "render/map_source.h"
#include "render/previewer.h"
#include "render/render_service.h"
#include "render/renderer.h"
#include "tests/testing/render_maps.h"
#include "tests/testing/temp_dir.h"

using namespace textile;
namespace fs = std::filesystem;

namespace {

// The latency goal on llvmpipe with 2 cores, 512 x 512 teapot in relief-shadow mode.
constexpr double kGoalUncachedMs = 150, kGoalCachedMs = 5;

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// CPU time of this process (server, llvmpipe's threads and the client), ms.
double ProcessCpuMs() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1e3 + (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e3;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * v.size())) - (q > 0 ? 1 : 0));
  return v[k];
}

// Step count against accuracy and time (docs/render.md, "Accuracy"): the plane from an oblique
// camera at the map's true relief and at 4 times it, every linear-search count fixed (min = max),
// and the adaptive default.
int StepsChart(const render::SampleMaps& maps, const fs::path& dir, int size) {
  fs::create_directories(dir);
  render::EglContext context;
  render::Renderer renderer;
  std::ofstream csv(dir / "steps.csv");
  csv << "label,relief_scale,linear_steps,binary_steps,psnr_db,draw_ms\n";
  Chart chart{"Relief mapping on the plane vs the CPU reference (" + std::to_string(size) +
                  " px, 6 bisections)",
              "linear-search steps per ray (fixed, log scale)", "PSNR (dB)", true};
  chart.y2_label = "draw time (ms)";
  chart.x_range = std::pair{0.8, 160.0};
  chart.key = "at graph 0.02, graph 0.64 left top";  // the empty space below the true-relief PSNR
  chart.width = 900;
  chart.height = 600;
  std::printf("map %dx%d, relief %.2f px deep (height_scale); images %dx%d\n", maps.albedo.cols, maps.albedo.rows,
              maps.height_scale, size, size);
  for (double relief_scale : {1.0, 4.0}) {
    const int colour = relief_scale == 1.0 ? 0 : 1;
    const std::string relief = relief_scale == 1.0 ? "true relief" : "relief x4";
    ChartSeries psnr_fixed{.name = "PSNR, " + relief, .colour = colour, .width = 2};
    ChartSeries ms_fixed{.name = "draw ms, " + relief, .colour = colour, .dashed = true, .width = 2,
                         .right_axis = true};
    ChartSeries psnr_default{.name = "PSNR, default steps, " + relief,
                             .style = SeriesStyle::kPoints, .colour = colour, .point_type = 7};
    ChartSeries ms_default{.name = "draw ms, default steps, " + relief, .style = SeriesStyle::kPoints,
                           .colour = colour, .point_type = 5, .right_axis = true};
    render::Scene base;
    base.geometry = render::Geometry::kPlane;
    base.camera = {false, 20, 45, 2.4, 35};
    base.mode = render::ShadingMode::kRelief;
    base.relief_scale = relief_scale;
    base.width = base.height = size;
    base.samples = 1;
    base.lights = {{false, {-1, -0.5, 0.8}, {1, 1, 1}}};
    const cv::Mat reference = render::RenderReference(base, maps);
    auto measure = [&](const render::Scene& scene, const std::string& label) {
      renderer.Render(scene, maps);  // compile, upload
      std::vector<double> ms;
      cv::Mat image;
      for (int i = 0; i < 7; ++i) {
        const render::RenderOutput out = renderer.Render(scene, maps);
        ms.push_back(out.timings.draw_ms);
        image = out.rgba;
      }
      const double psnr = render::Psnr(image, reference);
      const double p50 = Percentile(ms, 0.5);
      csv << label << "," << relief_scale << "," << scene.steps.max_steps << "," << scene.steps.binary_steps << ","
          << psnr << "," << p50 << "\n";
      std::printf("relief x%g %-8s linear %3d binary %d: PSNR %6.2f dB, draw %6.2f ms\n", relief_scale, label.c_str(),
                  scene.steps.max_steps, scene.steps.binary_steps, psnr, p50);
      ChartSeries& p = label == "fixed" ? psnr_fixed : psnr_default;
      ChartSeries& t = label == "fixed" ? ms_fixed : ms_default;
      p.x.push_back(scene.steps.max_steps);
      p.y.push_back(psnr);
      t.x.push_back(scene.steps.max_steps);
      t.y.push_back(p50);
    };
    for (int steps : {1, 2, 4, 8, 16, 32, 64, 128}) {
      render::Scene s = base;
      s.steps = {1000.0, steps, steps, base.steps.binary_steps};
      measure(s, "fixed");
    }
    measure(base, "default");
    for (ChartSeries* series : {&psnr_fixed, &ms_fixed, &psnr_default, &ms_default})
      chart.series.push_back(std::move(*series));
  }
  csv.close();
  chart.markers.push_back({35, "35 dB", 7, true});
  try {
    WriteChart(chart, dir / "steps.png");
  } catch (const std::exception& e) {
    std::cerr << "textile-render-bench: " << e.what() << "\n";
    return 1;
  }
  std::printf("wrote %s and %s\n", (dir / "steps.csv").c_str(), (dir / "steps.png").c_str());
  return 0;
}

// What a run measures, from the command line.
struct BenchOptions {
  std::string size = "512x512", maps_dir, steps_dir;
  std::vector<std::string> geometries = render::kGeometryNames.Names(),
                           modes = render::kShadingModeNames.Names();
  int repeat = 20, cached = 100, sample_size = 256, chart_size = 256, max_steps = 0, binary_steps = 0;
  double tiling = 2;
  bool json = false;
  int width = 0, height = 0;  // of --size
};

void AddFlags(CLI::App& app, BenchOptions* o) {
  app.add_option("--size", o->size, "image WxH")->capture_default_str();
  app.add_option("--geometries", o->geometries, "geometries to run")->capture_default_str();
  app.add_option("--modes", o->modes, "modes to run")->capture_default_str();
  app.add_option("--repeat", o->repeat, "uncached calls per configuration")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--cached", o->cached, "cached calls per configuration")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--tiling", o->tiling, "repeats of the sample across the plane's side")->capture_default_str();
  app.add_option("--max-steps", o->max_steps, "relief mapping's most linear-search steps (0: default)");
  app.add_option("--binary-steps", o->binary_steps, "relief mapping's bisections (0: default)");
  app.add_option("--maps", o->maps_dir, "a textile-reconstruct directory to render (default: a procedural surface)");
  app.add_option("--sample-size", o->sample_size, "side of the procedural surface")->capture_default_str();
  app.add_option("--steps-chart", o->steps_dir, "write the step-count chart into this directory instead");
  app.add_option("--chart-size", o->chart_size, "image side of the step-count chart's renders")->capture_default_str();
  app.add_flag("--json", o->json, "print {\"device\", \"results\": [...]} on stdout");
}

// One configuration's calls: the warm-up, the uncached and the cached ones.
struct ConfigTiming {
  v1::RenderResponse response;  // the last call's
  std::vector<double> uncached_ms, cached_ms;
  double first = 0, draw = 0, shadow = 0, encode = 0, cpu = 0;
};

// Times one geometry and mode through the service; throws when a call fails or the cache
// answers other than it should.
ConfigTiming MeasureConfig(v1::RenderService::Stub& stub, const BenchOptions& o,
                           const std::string& geometry, const std::string& mode) {
  v1::RenderRequest request;
  request.set_sample_id("bench");
  request.set_geometry(geometry);
  request.set_mode(mode);
  request.set_width(o.width);
  request.set_height(o.height);
  request.set_tiling(o.tiling);
  request.set_max_linear_steps(o.max_steps);
  request.set_binary_steps(o.binary_steps);
  auto call = [&](const v1::RenderRequest& r, v1::RenderResponse* response) {
    grpc::ClientContext context;
    const auto start = std::chrono::steady_clock::now();
    const grpc::Status s = stub.Render(&context, r, response);
    if (!s.ok()) throw std::runtime_error(geometry + "/" + mode + ": " + s.error_message());
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  ConfigTiming t;
  t.first = call(request, &t.response);  // warm-up
  const double cpu_start = ProcessCpuMs();
  for (int i = 0; i < o.repeat; ++i) {
    v1::RenderRequest r = request;
    r.mutable_camera()->set_azimuth_deg(30 + 1e-3 * (i + 1));
    t.uncached_ms.push_back(call(r, &t.response));
    if (t.response.cached()) throw std::runtime_error("an uncached call was served from the cache");
    t.draw += t.response.timings().draw_ms() / o.repeat;
    t.shadow += t.response.timings().shadow_ms() / o.repeat;
    t.encode += t.response.timings().encode_ms() / o.repeat;
  }
  t.cpu = (ProcessCpuMs() - cpu_start) / o.repeat;
  for (int i = 0; i < o.cached; ++i) {
    t.cached_ms.push_back(call(request, &t.response));
    if (!t.response.cached()) throw std::runtime_error("a repeated call missed the cache");
  }
  return t;
}

// The goal's configuration, 512 x 512 teapot in relief-shadow mode: met or missed.
void PrintGoal(FILE* table, double uncached_p50, double cached_p50) {
  std::fprintf(table, "goal (512x512 teapot relief-shadow): p50 %.1f ms uncached (goal <= %.0f: %s), %.2f ms cached "
               "(goal <= %.0f: %s)\n", uncached_p50, kGoalUncachedMs, uncached_p50 <= kGoalUncachedMs ? "met" : "missed",
               cached_p50, kGoalCachedMs, cached_p50 <= kGoalCachedMs ? "met" : "missed");
}

// Every geometry and mode through `stub`: the table and the JSON rows in `results`, and in
// `goal` the p50s (uncached, cached) of the goal's configuration when it ran; 1 when a
// configuration failed.
int MeasureAll(v1::RenderService::Stub& stub, const BenchOptions& o, FILE* table,
               nlohmann::ordered_json* results, std::optional<std::pair<double, double>>* goal) {
  int status = 0;
  std::fprintf(table, "%-9s %-14s %9s %10s %10s %10s %10s %9s %9s %9s %9s %9s\n", "geometry", "mode", "triangles",
               "p50_ms", "p99_ms", "cached_p50", "cached_p99", "draw_ms", "shadow_ms", "encode_ms", "cpu_ms",
               "first_ms");
  for (const std::string& geometry : o.geometries) {
    for (const std::string& mode : o.modes) {
      ConfigTiming t;
      try {
        t = MeasureConfig(stub, o, geometry, mode);
      } catch (const std::exception& e) {
        std::cerr << "textile-render-bench: " << e.what() << "\n";
        status = 1;
        continue;
      }
      std::fprintf(table, "%-9s %-14s %9lld %10.1f %10.1f %10.2f %10.2f %9.1f %9.1f %9.1f %9.1f %9.1f\n",
                   geometry.c_str(), mode.c_str(), static_cast<long long>(t.response.triangles()),
                   Percentile(t.uncached_ms, 0.5), Percentile(t.uncached_ms, 0.99), Percentile(t.cached_ms, 0.5),
                   Percentile(t.cached_ms, 0.99), t.draw, t.shadow, t.encode, t.cpu, t.first);
      std::fflush(table);
      for (bool is_cached : {false, true}) {
        const auto& ms = is_cached ? t.cached_ms : t.uncached_ms;
        results->push_back({{"geometry", geometry}, {"mode", mode}, {"width", o.width}, {"height", o.height},
                            {"cached", is_cached}, {"triangles", t.response.triangles()},
                            {"p50_ms", Percentile(ms, 0.5)}, {"p99_ms", Percentile(ms, 0.99)}});
      }
      if (geometry == "teapot" && mode == "relief-shadow" && o.width == 512 && o.height == 512) {
        *goal = {Percentile(t.uncached_ms, 0.5), Percentile(t.cached_ms, 0.5)};
      }
    }
  }
  return status;
}

// The service in process over a store holding `surface`, measured through a loopback client.
int RunBench(const BenchOptions& o, const Surface& surface) {
  const testing::TempDir store_dir("textile_render_bench");
  auto store = store::FeatureStore::Open(store_dir.path());
  testing::CommitSurface(*store, o.maps_dir.empty() ? surface : io::ReadSurface(o.maps_dir, "bench"));
  render::RenderQueue queue({});
  if (!queue.available()) {
    std::cerr << "textile-render-bench: " << queue.unavailable_reason() << "\n";
    return 1;
  }
  render::StoreMapSource maps(*store);
  render::Previewer previewer(maps, queue);
  render::RenderServiceImpl service(previewer);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  auto server = builder.BuildAndStart();
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  auto stub = v1::RenderService::NewStub(
      grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials(), args));

  const std::string load_before = LoadAverage();
  const auto sample = maps.Load("bench");
  std::fprintf(stderr, "textile-render-bench: %s; sample %dx%d, relief %.2f px deep; images %dx%d, tiling %g; load "
               "average %s\n", queue.device().c_str(), sample->albedo.cols, sample->albedo.rows, sample->height_scale,
               o.width, o.height, o.tiling, load_before.c_str());
  // With --json the table goes to stderr, so stdout is the JSON alone.
  FILE* table = o.json ? stderr : stdout;
  nlohmann::ordered_json results = nlohmann::ordered_json::array();
  std::optional<std::pair<double, double>> goal;
  const int status = MeasureAll(*stub, o, table, &results, &goal);
  std::fprintf(stderr, "textile-render-bench: load average before %s, after %s\n", load_before.c_str(),
               LoadAverage().c_str());
  if (goal) PrintGoal(table, goal->first, goal->second);
  if (o.json) std::cout << nlohmann::ordered_json{{"device", queue.device()}, {"results", results}}.dump(1) << "\n";
  server->Shutdown();
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"textile-render-bench: render latency per geometry and mode through the gRPC service"};
  BenchOptions o;
  AddFlags(app, &o);
  CLI11_PARSE(app, argc, argv);

  Surface surface = testing::ProceduralSurface(21, o.sample_size, 3, "bench");
  if (!o.steps_dir.empty()) {
    render::SampleMaps maps = o.maps_dir.empty() ? testing::MapsOf(testing::ProceduralSurface(21, 128, 3, "chart"))
                                                 : *render::LoadMapsFromDirectory(o.maps_dir);
    return StepsChart(maps, o.steps_dir, o.chart_size);
  }
  if (std::sscanf(o.size.c_str(), "%dx%d", &o.width, &o.height) != 2) {
    std::cerr << "textile-render-bench: --size WxH\n";
    return 2;
  }
  return RunBench(o, surface);
}
