#include "query/eval/photometric_sweeps.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "indexer/io/diligent_format.h"
#include "indexer/io/npy.h"
#include "indexer/photometric/integration.h"
#include "indexer/photometric/light_subset.h"
#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/photometric_stereo.h"
#include "indexer/photometric/reconstruct_error.h"
#include "query/eval/labelled_set.h"
#include "query/eval/synthetic_capture.h"

namespace textile::eval {
namespace fs = std::filesystem;
using photometric::PsMethod;

namespace {

// Weaves of the sweeps' textiles: relief of different depth and direction.
const std::vector<synth::Weave> kSweepWeaves = {synth::Weave::kTwill22, synth::Weave::kSatin5,
                                                synth::Weave::kBasket2, synth::Weave::kHerringbone,
                                                synth::Weave::kPlain};

CaptureConditions Nominal(int size) {
  CaptureConditions c;
  c.size = size;
  c.lights = synth::RingLights(6, 45);
  c.render.noise_sigma = 0.002;
  c.render.cast_shadows = true;
  return c;
}

// Six lights on the great circle through the view axis in the x-z plane (angles -60..60 deg
// from the view axis), each lifted out of that plane by +-elevation: exactly coplanar at 0.
std::vector<synth::Light> NearCoplanarLights(double elevation_deg) {
  std::vector<synth::Light> lights;
  const double e = elevation_deg * M_PI / 180;
  for (int i = 0; i < 6; ++i) {
    const double phi = (-60 + 24.0 * i) * M_PI / 180;
    const double sign = i % 2 ? 1 : -1;
    synth::Light l;
    l.direction = cv::normalize(cv::Vec3d(std::sin(phi) * std::cos(e), sign * std::sin(e),
                                          std::cos(phi) * std::cos(e)));
    lights.push_back(l);
  }
  return lights;
}

struct SweepDef {
  Sweep sweep;
  std::function<void(double x, CaptureConditions*)> apply;
  bool aux_condition = false;  // aux: the light matrix's condition number
  bool aux_shadows = false;    // aux: shadowed fraction of the observations (%)
};

std::vector<SweepDef> Definitions(bool quick) {
  auto pick = [quick](std::vector<double> full, std::vector<double> few) {
    return quick ? few : full;
  };
  std::vector<SweepDef> defs;
  const std::string error = "mean angular error (deg)";
  auto add = [&](std::string id, std::string title, std::string x_label, std::vector<double> x,
                 double reference, bool below, bool above,
                 std::function<void(double, CaptureConditions*)> apply) {
    SweepDef d;
    d.sweep.id = "ps_" + id;
    d.sweep.title = "Photometric stereo: " + title;
    d.sweep.x_label = std::move(x_label);
    d.sweep.y_label = error;
    d.sweep.x = std::move(x);
    d.sweep.reference = int(std::find(d.sweep.x.begin(), d.sweep.x.end(), reference) - d.sweep.x.begin());
    if (d.sweep.reference == int(d.sweep.x.size())) throw std::logic_error("sweep reference");
    d.sweep.search_below = below;
    d.sweep.search_above = above;
    d.sweep.rule = kErrorDoubles;
    d.apply = std::move(apply);
    defs.push_back(std::move(d));
  };
  add("noise", "error against sensor noise", "read noise sigma (% of full scale)",
      pick({0, 0.1, 0.2, 0.5, 1, 2, 5}, {0, 0.2, 1, 5}), 0.2, true, true,
      [](double x, CaptureConditions* c) { c->render.noise_sigma = x / 100; });
  add("lights", "error against the number of lights (ring at slant 45 deg)", "lights (count)",
      pick({3, 4, 5, 6, 8, 12, 16, 24}, {3, 4, 6, 12}), quick ? 12 : 24, true, false,
      [](double x, CaptureConditions* c) { c->lights = synth::RingLights(int(x), 45); });
  defs.back().aux_condition = true;
  add("slant", "error against light slant (6 lights)", "light slant from the view axis (deg)",
      pick({5, 10, 20, 30, 45, 60, 70, 80}, {5, 20, 45, 70}), 45, true, true,
      [](double x, CaptureConditions* c) { c->lights = synth::RingLights(6, x); });
  defs.back().aux_condition = true;
  add("coplanar", "error against coplanarity (6 lights near one plane)",
      "elevation of the lights out of a common plane (deg)",
      pick({0, 0.5, 1, 2, 5, 10, 20, 30}, {0, 2, 10, 30}), 30, true, false,
      [](double x, CaptureConditions* c) { c->lights = NearCoplanarLights(x); });
  defs.back().aux_condition = true;
  add("shadows", "error against cast shadows (deeper relief)",
      "relief depth (x the textile's yarn thickness)", pick({0.5, 1, 1.5, 2, 3, 4}, {0.5, 2, 4}),
      0.5, false, true, [](double x, CaptureConditions* c) { c->relief = x; });
  defs.back().aux_shadows = true;
  add("specular", "error against specular highlights (Blinn-Phong, exponent 40)",
      "specular weight k_s", pick({0, 0.05, 0.1, 0.2, 0.3, 0.5}, {0, 0.1, 0.5}), 0, false, true,
      [](double x, CaptureConditions* c) { c->render.specular = x; });
  add("light_direction_error", "error against miscalibrated light directions",
      "error of each light direction told to the solver (deg)",
      pick({0, 1, 2, 5, 10, 15}, {0, 2, 10}), 0, false, true,
      [](double x, CaptureConditions* c) { c->direction_error_deg = x; });
  add("light_intensity_error", "error against miscalibrated light intensities",
      "error of each light intensity told to the solver (+-%)",
      pick({0, 5, 10, 20, 30, 50}, {0, 10, 50}), 0, false, true,
      [](double x, CaptureConditions* c) { c->intensity_error = x / 100; });
  return defs;
}

double SolveError(const SyntheticCapture& capture, PsMethod method) {
  photometric::PsOptions options;
  options.method = method;
  options.num_threads = 1;
  try {
    const photometric::PsResult r = photometric::SolvePhotometricStereo(capture.sample, options);
    return photometric::MeanAngularErrorDeg(r.normal, capture.truth.normal, capture.sample.mask);
  } catch (const photometric::ReconstructError&) {
    return NAN;  // refused (ill-conditioned lights)
  }
}

}  // namespace

std::vector<Sweep> RunPhotometricSweeps(const PhotometricSweepOptions& o) {
  std::vector<SweepDef> defs = Definitions(o.quick);
  const std::vector<PsMethod> methods = {PsMethod::kLeastSquares, PsMethod::kRobust};
  struct Job {
    int sweep, point, textile;
  };
  std::vector<Job> jobs;
  for (int s = 0; s < int(defs.size()); ++s)
    for (int p = 0; p < int(defs[s].sweep.x.size()); ++p)
      for (int t = 0; t < o.textiles; ++t) jobs.push_back({s, p, t});
  // [job][method] error, and the job's aux value.
  std::vector<std::vector<double>> errors(jobs.size(), std::vector<double>(methods.size()));
  std::vector<double> aux(jobs.size(), 0);
  ParallelFor(jobs.size(), o.threads, "textile-eval photometric sweeps", [&](size_t j) {
    const Job& job = jobs[j];
    const SweepDef& def = defs[job.sweep];
    CaptureConditions c = Nominal(o.size);
    def.apply(def.sweep.x[job.point], &c);
    const synth::TextileSpec spec = EvalTextile(o.seed, job.textile, kSweepWeaves, o.size, false);
    const double rotation = 360 * synth::HashUniform(o.seed, job.textile, 0x907a);
    // The same seed at every point of a sweep: the curves differ by the swept condition only.
    const uint64_t seed = synth::HashCombine(o.seed, job.textile);
    const SyntheticCapture capture = Capture(spec, rotation, c, seed, "sweep");
    for (size_t m = 0; m < methods.size(); ++m) errors[j][m] = SolveError(capture, methods[m]);
    if (def.aux_condition) aux[j] = photometric::LightConditionNumber(capture.sample.light_directions);
    if (def.aux_shadows) {
      double sum = 0;
      for (double f : capture.stats.shadowed_fraction) sum += f;
      aux[j] = 100 * sum / std::max<size_t>(1, capture.stats.shadowed_fraction.size());
    }
    return true;
  });

  std::vector<Sweep> out;
  for (int s = 0; s < int(defs.size()); ++s) {
    Sweep sweep = defs[s].sweep;
    const size_t n = sweep.x.size();
    if (defs[s].aux_condition) sweep.aux_label = "condition number of the light matrix";
    if (defs[s].aux_shadows) sweep.aux_label = "observations in cast shadow (%)";
    if (!sweep.aux_label.empty()) sweep.aux.assign(n, 0);
    for (size_t m = 0; m < methods.size(); ++m)
      sweep.curves.push_back({photometric::ToString(methods[m]), std::vector<double>(n, 0), {}, {}});
    for (size_t j = 0; j < jobs.size(); ++j) {
      if (jobs[j].sweep != s) continue;
      for (size_t m = 0; m < methods.size(); ++m)
        sweep.curves[m].y[jobs[j].point] += errors[j][m] / o.textiles;  // NaN stays NaN
      if (!sweep.aux.empty()) sweep.aux[jobs[j].point] += aux[j] / o.textiles;
    }
    sweep.FindBreaks();
    out.push_back(std::move(sweep));
  }
  return out;
}

std::vector<DiligentResult> RunDiligent(const fs::path& root, const std::vector<int>& light_counts,
                                        int threads) {
  std::vector<fs::path> objects;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory() && fs::exists(e.path() / "normal_gt.npy")) objects.push_back(e.path());
  std::sort(objects.begin(), objects.end());
  if (objects.empty())
    throw std::runtime_error(root.string() + ": no object directory with normal_gt.npy");
  std::vector<DiligentResult> out;
  for (const fs::path& dir : objects) {
    std::string object = dir.filename().string();
    if (object.size() > 3 && object.ends_with("PNG")) object.resize(object.size() - 3);
    const PhotometricSample sample = io::ReadPhotometricSample(dir, object);
    const cv::Mat gt = io::ReadNpy(dir / "normal_gt.npy");
    struct Job {
      PsMethod method;
      int lights;
    };
    std::vector<Job> jobs;
    std::vector<int> counts = light_counts;
    counts.push_back(sample.num_lights());
    std::sort(counts.begin(), counts.end());
    counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
    for (PsMethod method : {PsMethod::kLeastSquares, PsMethod::kRobust})
      for (int count : counts)
        if (count <= sample.num_lights() && (method == PsMethod::kLeastSquares || count >= 4))
          jobs.push_back({method, count});
    std::vector<DiligentResult> results(jobs.size());
    ParallelFor(jobs.size(), threads, "textile-eval diligent " + object, [&](size_t j) {
      const PhotometricSample subset = photometric::SelectLights(
          sample, photometric::SpreadLightSubset(sample.light_directions, jobs[j].lights));
      photometric::PsOptions options;
      options.method = jobs[j].method;
      options.num_threads = 1;
      const double start = ThreadCpuMs();
      const photometric::PsResult r = photometric::SolvePhotometricStereo(subset, options);
      results[j] = {object, photometric::ToString(jobs[j].method), jobs[j].lights,
                    photometric::MeanAngularErrorDeg(r.normal, gt, sample.mask),
                    ThreadCpuMs() - start};
      return true;
    });
    out.insert(out.end(), results.begin(), results.end());
  }
  return out;
}

IntegrationResult RunIntegrationStudy(uint64_t seed, int size, int textiles, bool quick,
                                      int threads) {
  IntegrationResult r;
  Sweep& s = r.sweep;
  s.id = "integration";
  s.title = "Integration: height error against rotation (0 deg: periodic tile)";
  s.x_label = "rotation of the textile in the tile (deg)";
  s.y_label = "height RMSE against ground truth (px)";
  s.x = quick ? std::vector<double>{0, 15, 45} : std::vector<double>{0, 2, 5, 10, 15, 30, 45, 60, 90};
  s.reference = 0;
  s.rule = kErrorDoubles;
  const std::vector<photometric::Integrator> integrators = {
      photometric::Integrator::kFrankotChellappa, photometric::Integrator::kDctPoisson};
  const int points = int(s.x.size()) + 1;  // the last: rotation 0, not fitted to the tile
  std::vector<std::vector<double>> rmse(points * textiles, std::vector<double>(2));
  std::vector<std::vector<double>> ms(points * textiles, std::vector<double>(2));
  std::vector<double> relief(points * textiles);
  ParallelFor(rmse.size(), threads, "textile-eval integration", [&](size_t j) {
    const int point = int(j) / textiles, t = int(j) % textiles;
    const bool unfitted = point == int(s.x.size());
    const double rotation = unfitted ? 0 : s.x[point];
    const synth::TextileSpec spec = EvalTextile(seed, t, kSweepWeaves, size, !unfitted);
    const synth::GroundTruth truth = synth::GenerateSurface(spec, size, size, rotation);
    const cv::Mat mask(size, size, CV_8UC1, cv::Scalar(255));
    cv::Scalar mean, std;
    cv::meanStdDev(truth.height, mean, std);
    relief[j] = std[0];
    for (int i = 0; i < 2; ++i) {
      const double start = ThreadCpuMs();
      const cv::Mat h = photometric::IntegrateGradients(truth.p, truth.q, mask, integrators[i]);
      ms[j][i] = ThreadCpuMs() - start;
      cv::Mat diff = h - (truth.height - mean[0]);
      rmse[j][i] = std::sqrt(cv::mean(diff.mul(diff))[0]);
    }
    return true;
  });
  for (int i = 0; i < 2; ++i)
    s.curves.push_back({photometric::ToString(integrators[i]), std::vector<double>(s.x.size(), 0), {}, {}});
  double fc_unfitted = 0, dct_unfitted = 0;
  for (size_t j = 0; j < rmse.size(); ++j) {
    const int point = int(j) / textiles;
    for (int i = 0; i < 2; ++i) {
      if (point < int(s.x.size())) s.curves[i].y[point] += rmse[j][i] / textiles;
      r.fc_ms += i == 0 ? ms[j][i] / rmse.size() : 0;
      r.dct_ms += i == 1 ? ms[j][i] / rmse.size() : 0;
    }
    if (point == int(s.x.size())) {
      fc_unfitted += rmse[j][0] / textiles;
      dct_unfitted += rmse[j][1] / textiles;
    }
    r.relief_std += relief[j] / rmse.size();
  }
  r.fc_unfitted = fc_unfitted;
  r.dct_unfitted = dct_unfitted;
  s.FindBreaks();
  return r;
}

}  // namespace textile::eval
