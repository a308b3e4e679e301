#include "query/eval/retrieval_study.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <stdexcept>

#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/reconstruct.h"
#include "indexer/synth/textile_spec.h"
#include "query/eval/synthetic_capture.h"

namespace textile::eval {
using features::DataType;
using query::FusionEntry;
using query::Transform;

namespace {

std::vector<DataType> SetDataTypes(const LabelledSet& set) {
  std::vector<DataType> data;
  if (set.items.empty()) return data;
  for (const features::FeatureVector& v : set.items[0].features)
    if (std::find(data.begin(), data.end(), v.data) == data.end()) data.push_back(v.data);
  return data;
}

// "albedo" when every entry is on albedo data (the plain-image default), else "photometric".
std::string FusedData(std::span<const FusionEntry> entries) {
  for (const FusionEntry& e : entries)
    if (e.data != DataType::kAlbedo) return "photometric";
  return "albedo";
}

}  // namespace

std::string FusionGroupName(std::span<const FusionEntry> entries) {
  return "fused:" + query::ToString(entries);
}

namespace {

// Mean of one timing over the items that carry it; NaN when none does.
double MeanTiming(const LabelledSet& set, const std::string& name) {
  double sum = 0;
  int n = 0;
  for (const Item& item : set.items) {
    auto it = item.extract_ms.find(name);
    if (it == item.extract_ms.end()) continue;
    sum += it->second;
    ++n;
  }
  return n ? sum / n : NAN;
}

const std::vector<synth::Weave> kAllWeaves;  // empty: every weave, cycled

}  // namespace

std::vector<FusionEntry> SetDefaultFusion(const LabelledSet& set) {
  const std::vector<DataType> data = SetDataTypes(set);
  const std::span<const FusionEntry> d = query::DefaultFusion(data);
  return {d.begin(), d.end()};
}

int VectorBytes(const LabelledSet& set, std::span<const FusionEntry> entries) {
  if (set.items.empty()) return 0;
  std::set<std::pair<DataType, features::Method>> seen;
  int bytes = 0;
  for (const FusionEntry& e : entries) {
    if (!seen.insert({e.data, e.method}).second) continue;
    for (const features::FeatureVector& v : set.items[0].features)
      if (v.data == e.data && v.method == e.method) bytes += int(v.values.size() * sizeof(float));
  }
  return bytes;
}

RankingRow ScoreFusion(const LabelledSet& set, const SetEvaluation& evaluation,
                       std::span<const FusionEntry> entries, bool with_curve) {
  const DistanceMatrices& m = evaluation.matrices;
  const std::optional<Combination> c = Resolve(m, entries);
  if (!c) throw std::invalid_argument(set.name + ": the fusion " + query::ToString(entries) +
                                      " names a table the set lacks");
  const std::vector<query::JudgedRanking> rankings = Rank(set, m, *c, m.median_scale);
  const query::RetrievalScores scores = query::Score(rankings);
  RankingRow row;
  row.set = set.name;
  row.method = "fused";
  row.data = FusedData(entries);
  row.table = query::ToString(entries);
  row.p_at_1 = scores.p_at_1;
  row.map = scores.map;
  row.vector_bytes = VectorBytes(set, entries);
  // Extraction: timed as one group when the featuriser had it, else the tables' sum.
  row.extract_ms = MeanTiming(set, FusionGroupName(entries));
  const bool timed_group = std::isfinite(row.extract_ms);
  if (!timed_group) row.extract_ms = 0;
  std::set<std::string> stored;
  for (const auto& [t, w] : *c) {
    row.query_ms += m.scan_ms[t];
    const FusionEntry& e = m.tables[t];
    const std::string name = features::ToString(e.method) + "/" + features::ToString(e.data);
    if (!timed_group && stored.insert(name).second) row.extract_ms += MeanTiming(set, name);
  }
  if (with_curve) row.curve = query::CutoffCurve(rankings);
  return row;
}

SetEvaluation EvaluateSet(const LabelledSet& set, int threads, bool with_curves) {
  SetEvaluation out;
  out.set = set.name;
  out.classes = int(set.classes.size());
  out.query_backend = "brute-force scan (features::OffsetInvariantDistance over the gallery)";
  out.matrices = ComputeMatrices(set, true, {}, threads);
  const DistanceMatrices& m = out.matrices;
  out.queries = int(m.queries.size());
  out.gallery = int(m.gallery.size());
  int photometric = 0;
  for (const Item& item : set.items) {
    if (item.reconstruct_ms <= 0) continue;
    out.reconstruct_ms += item.reconstruct_ms;
    ++photometric;
  }
  if (photometric) out.reconstruct_ms /= photometric;
  for (int t = 0; t < int(m.tables.size()); ++t) {
    const FusionEntry& e = m.tables[t];
    if (e.transform != Transform::kNone) continue;
    const std::vector<query::JudgedRanking> rankings = Rank(set, m, {{t, 1.0}}, m.median_scale);
    const query::RetrievalScores scores = query::Score(rankings);
    RankingRow row;
    row.set = set.name;
    row.method = features::ToString(e.method);
    row.data = features::ToString(e.data);
    row.table = query::TableName(e);
    row.p_at_1 = scores.p_at_1;
    row.map = scores.map;
    row.extract_ms = MeanTiming(set, row.table);
    if (!std::isfinite(row.extract_ms)) row.extract_ms = 0;
    row.query_ms = m.scan_ms[t];
    row.vector_bytes = VectorBytes(set, std::span(&e, 1));
    if (with_curves) row.curve = query::CutoffCurve(rankings);
    out.rows.push_back(std::move(row));
  }
  const std::vector<FusionEntry> fused = SetDefaultFusion(set);
  out.rows.push_back(ScoreFusion(set, out, fused, with_curves));
  return out;
}

LabelledSet BuildThesisSet(const ThesisOptions& o, const Featuriser& featuriser,
                           std::vector<double>* normal_error_deg) {
  LabelledSet set{"thesis", {}, {}, true, {}};
  for (int k = 0; k < o.textiles; ++k) set.classes.push_back(EvalClassName(kAllWeaves, k));
  CaptureConditions conditions;
  conditions.size = o.size;
  conditions.lights = synth::RingLights(o.lights, 45);
  conditions.render.noise_sigma = 0.002;
  conditions.render.cast_shadows = true;
  std::vector<Job> jobs;
  std::vector<double> errors(size_t(o.textiles) * o.orientations, NAN);
  for (int k = 0; k < o.textiles; ++k) {
    for (int r = 0; r < o.orientations; ++r) {
      const int index = k * o.orientations + r;
      jobs.push_back([=, &featuriser, &set, &errors] {
        const synth::TextileSpec spec = EvalTextile(o.seed, k, kAllWeaves, o.size, false);
        const double rotation = 360 * synth::HashUniform(o.seed, k, 0x7e5150 + r);
        const std::string id = set.classes[k] + "_r" + std::to_string(r);
        const SyntheticCapture capture =
            Capture(spec, rotation, conditions, synth::HashCombine(o.seed, index), id);
        photometric::ReconstructOptions reconstruct;
        reconstruct.ps.method = photometric::PsMethod::kRobust;
        reconstruct.ps.num_threads = 1;
        const double start = ThreadCpuMs();
        const Surface surface = photometric::Reconstruct(capture.sample, reconstruct);
        const double reconstruct_ms = ThreadCpuMs() - start;
        errors[index] = photometric::MeanAngularErrorDeg(surface.normal, capture.truth.normal,
                                                         surface.mask);
        Item item = MakeItem(id, k, surface, featuriser, index < o.timed_items);
        item.reconstruct_ms = reconstruct_ms;
        return std::vector<Item>{std::move(item)};
      });
    }
  }
  set.items = RunJobs(jobs, o.threads, "textile-eval thesis captures", &set.errors);
  if (normal_error_deg) *normal_error_deg = errors;
  return set;
}

namespace {

struct RetrievalSweepDef {
  Sweep sweep;
  // Sets the query capture's conditions and rotation for x (rotation preset: the class's
  // random query rotation).
  std::function<void(double x, CaptureConditions*, double* rotation)> apply;
};

std::vector<RetrievalSweepDef> RetrievalDefinitions(bool quick) {
  auto pick = [quick](std::vector<double> full, std::vector<double> few) {
    return quick ? few : full;
  };
  std::vector<RetrievalSweepDef> defs;
  auto add = [&](std::string id, std::string title, std::string x_label, std::vector<double> x,
                 double reference, bool below, bool above, bool log_x,
                 std::function<void(double, CaptureConditions*, double*)> apply) {
    RetrievalSweepDef d;
    d.sweep.id = "retrieval_" + id;
    d.sweep.title = "Retrieval: mAP against " + title;
    d.sweep.x_label = std::move(x_label);
    d.sweep.y_label = "mAP";
    d.sweep.x = std::move(x);
    d.sweep.reference =
        int(std::find(d.sweep.x.begin(), d.sweep.x.end(), reference) - d.sweep.x.begin());
    if (d.sweep.reference == int(d.sweep.x.size())) throw std::logic_error("sweep reference");
    d.sweep.search_below = below;
    d.sweep.search_above = above;
    d.sweep.log_x = log_x;
    d.sweep.rule = kMapFallsByATenth;
    d.apply = std::move(apply);
    defs.push_back(std::move(d));
  };
  std::vector<double> angles;
  for (double a = 0; a <= 180; a += quick ? 45 : 7.5) angles.push_back(a);
  add("rotation", "query rotation (continuous)", "rotation of the query capture (deg)", angles, 0,
      false, true, false, [](double x, CaptureConditions*, double* rotation) { *rotation = x; });
  add("noise", "read noise of the query capture", "read noise sigma (% of full scale)",
      pick({0, 0.2, 0.5, 1, 2, 5}, {0.2, 1, 5}), 0.2, false, true, false,
      [](double x, CaptureConditions* c, double*) { c->render.noise_sigma = x / 100; });
  add("blur", "defocus blur of the query capture", "Gaussian blur sigma (px)",
      pick({0, 0.5, 1, 1.5, 2, 3, 4}, {0, 1, 3}), 0, false, true, false,
      [](double x, CaptureConditions* c, double*) { c->blur_sigma_px = x; });
  add("scale", "scale change of the query", "scale of the query textile (x the gallery's)",
      pick({0.5, 0.63, 0.8, 1, 1.25, 1.6, 2}, {0.63, 1, 1.6}), 1, true, true, true,
      [](double x, CaptureConditions* c, double*) { c->scale = x; });
  add("illumination_slant", "illumination direction of the query capture",
      "light slant of the query capture (deg; gallery 45)",
      pick({15, 25, 35, 45, 55, 65, 75}, {25, 45, 65}), 45, true, true, false,
      [](double x, CaptureConditions* c, double*) { c->lights = synth::RingLights(4, x); });
  add("lights", "number of lights of the query capture",
      "lights of the query capture (ring at slant 45 deg; gallery 4)",
      pick({3, 4, 6, 8, 12}, {3, 4, 8}), 4, true, true, false,
      [](double x, CaptureConditions* c, double*) { c->lights = synth::RingLights(int(x), 45); });
  add("illumination_level", "illumination level of the query capture (uncalibrated)",
      "light intensity of the query capture (x the nominal, solver told 1)",
      pick({0.25, 0.5, 0.75, 1, 1.5, 2}, {0.5, 1, 2}), 1, true, true, true,
      [](double x, CaptureConditions* c, double*) {
        for (synth::Light& l : c->lights) l.intensity = cv::Vec3d(x, x, x);
      });
  return defs;
}

}  // namespace

std::vector<Sweep> RunRetrievalSweeps(const RetrievalSweepOptions& o, const Featuriser& featuriser) {
  CaptureConditions nominal;
  nominal.size = o.size;
  nominal.lights = synth::RingLights(4, 45);
  nominal.render.noise_sigma = 0.002;
  nominal.render.cast_shadows = true;
  photometric::ReconstructOptions reconstruct;
  reconstruct.ps.method = photometric::PsMethod::kRobust;
  reconstruct.ps.num_threads = 1;
  std::vector<std::string> classes;
  for (int k = 0; k < o.classes; ++k) classes.push_back(EvalClassName(kAllWeaves, k));
  auto spec_of = [&](int k) { return EvalTextile(o.seed, k, kAllWeaves, o.size, false); };
  auto featurise = [&](const synth::TextileSpec& spec, double rotation,
                       const CaptureConditions& c, uint64_t seed, const std::string& id, int k) {
    const SyntheticCapture capture = Capture(spec, rotation, c, seed, id);
    return MakeItem(id, k, photometric::Reconstruct(capture.sample, reconstruct), featuriser,
                    false);
  };

  // The gallery: per class a capture at 0 deg and one at a random rotation.
  std::vector<Item> gallery(size_t(o.classes) * 2);
  ParallelFor(gallery.size(), o.threads, "textile-eval retrieval gallery", [&](size_t i) {
    const int k = int(i) / 2, g = int(i) % 2;
    const double rotation = g == 0 ? 0 : 360 * synth::HashUniform(o.seed, k, 0x6a11);
    gallery[i] = featurise(spec_of(k), rotation, nominal, synth::HashCombine(o.seed, 1000 + i),
                           classes[k] + "_g" + std::to_string(g), k);
    gallery[i].query = false;
    return true;
  });

  std::vector<RetrievalSweepDef> defs = RetrievalDefinitions(o.quick);
  struct Job {
    int sweep, point, k;
  };
  std::vector<Job> jobs;
  for (int s = 0; s < int(defs.size()); ++s)
    for (int p = 0; p < int(defs[s].sweep.x.size()); ++p)
      for (int k = 0; k < o.classes; ++k) jobs.push_back({s, p, k});
  std::vector<Item> queries(jobs.size());
  std::vector<std::string> errors(jobs.size());
  ParallelFor(jobs.size(), o.threads, "textile-eval retrieval sweeps", [&](size_t j) {
    const Job& job = jobs[j];
    CaptureConditions c = nominal;
    double rotation = 360 * synth::HashUniform(o.seed, job.k, 0x9e47);
    defs[job.sweep].apply(defs[job.sweep].sweep.x[job.point], &c, &rotation);
    try {
      queries[j] = featurise(spec_of(job.k), rotation, c, synth::HashCombine(o.seed, 5000 + job.k),
                             classes[job.k] + "_q", job.k);
    } catch (const std::exception& e) {
      errors[j] = e.what();
      return false;
    }
    queries[j].gallery = false;
    return true;
  });

  std::vector<Sweep> out;
  for (int s = 0; s < int(defs.size()); ++s) {
    Sweep sweep = defs[s].sweep;
    const size_t n = sweep.x.size();
    for (size_t p = 0; p < n; ++p) {
      LabelledSet set{sweep.id, classes, gallery, false, {}};
      for (size_t j = 0; j < jobs.size(); ++j)
        if (jobs[j].sweep == s && jobs[j].point == int(p) && errors[j].empty())
          set.items.push_back(queries[j]);
      const std::vector<FusionEntry> fused = SetDefaultFusion(set);
      std::set<std::string> only;
      for (const features::FeatureVector& v : gallery[0].features)
        only.insert(features::ToString(v.method) + "/" + features::ToString(v.data));
      for (const FusionEntry& e : fused) only.insert(query::TableName(e));
      const DistanceMatrices m = ComputeMatrices(set, true, only, 1, "");
      int curve = 0;
      for (int t = 0; t < int(m.tables.size()); ++t) {
        if (m.tables[t].transform != Transform::kNone) continue;
        if (p == 0) sweep.curves.push_back({query::TableName(m.tables[t]), std::vector<double>(n, NAN), {}, {}});
        sweep.curves[curve++].y[p] = MeanAp(set, m, {{t, 1.0}}, m.median_scale);
      }
      if (p == 0) sweep.curves.push_back({"fused", std::vector<double>(n, NAN), {}, {}});
      sweep.curves[curve].y[p] = MeanAp(set, m, *Resolve(m, fused), m.median_scale);
    }
    sweep.FindBreaks();
    out.push_back(std::move(sweep));
  }
  return out;
}

}  // namespace textile::eval
