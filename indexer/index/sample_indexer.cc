#include "indexer/index/sample_indexer.h"

#include <algorithm>
#include <mutex>

#include "indexer/core/sample_error.h"
#include "indexer/core/timing.h"
#include "indexer/index/content_hash.h"
#include "indexer/features/featurise.h"
#include "indexer/io/diligent_format.h"
#include "indexer/store/schema.h"
#include "indexer/store/surface_records.h"

namespace textile::index {

std::string OptionsFingerprint(const IndexOptions& options) {
  const auto& r = options.reconstruct;
  return "schema=" + std::to_string(store::kSchemaVersion) +
         ";ps=" + photometric::ToString(r.ps.method) +
         ";max_condition=" + std::to_string(r.ps.max_condition_number) +
         ";integrator=" + photometric::ToString(r.integrator) +
         (r.estimate_intensities ? ";estimate_intensities" : "") +  // absent: earlier hashes hold
         ";maps=" + (options.map_encoding == store::MapEncoding::kPng ? "png" : "raw") +
         (options.float_maps ? "+float32" : "") +  // store/surface_records.h: older stores re-index
         ";features=" + features::FeaturiseFingerprint();
}

store::SampleRecords BuildRecords(const io::CatalogueEntry& entry, const PhotometricSample& sample,
                                  const Surface& surface,
                                  const photometric::ReconstructReport& report,
                                  const std::string& content_hash, const IndexOptions& options,
                                  StageTimes* times) {
  store::SampleRecords records;
  StageClock clock;
  records.features = features::Featurise(surface);
  for (auto& f : records.features) f.set_sample_id(entry.id);
  times->Add(Stage::kFeatures, clock);

  clock.Restart();
  records.maps = store::EncodeSurfaceMaps(surface, options.map_encoding, options.float_maps);
  times->Add(Stage::kMaps, clock);

  clock.Restart();
  proto::SampleMeta& meta = records.meta;
  meta.set_id(entry.id);
  meta.set_class_name(entry.class_name);
  meta.set_source_path(entry.path.string());
  meta.set_content_hash(content_hash);
  meta.set_width(surface.width());
  meta.set_height(surface.height_px());
  meta.set_has_geometry(surface.has_geometry);
  for (int i = 0; i < sample.num_lights(); ++i) {
    proto::Light* light = meta.add_lights();
    const cv::Vec3d& d = sample.light_directions[i];
    light->set_x(static_cast<float>(d[0]));
    light->set_y(static_cast<float>(d[1]));
    light->set_z(static_cast<float>(d[2]));
    // The intensities the solve used: estimated ones under --estimate-intensities.
    const std::vector<cv::Vec3d>& used = report.estimated_intensities.empty()
                                             ? sample.light_intensities
                                             : report.estimated_intensities;
    const cv::Vec3d e = i < static_cast<int>(used.size()) ? used[i] : cv::Vec3d(1, 1, 1);
    light->set_r(static_cast<float>(e[0]));
    light->set_g(static_cast<float>(e[1]));
    light->set_b(static_cast<float>(e[2]));
  }
  proto::ReconstructionQuality* q = meta.mutable_quality();
  q->set_condition_number(report.condition_number);
  q->set_rms_residual(report.rms_residual);
  q->set_shadow_fraction(report.rejected_fraction);
  q->set_pixels(report.pixels);
  q->set_method(photometric::ToString(options.reconstruct.ps.method));
  q->set_integration(photometric::ToString(options.reconstruct.integrator));
  meta.set_indexed_unix_ms(UnixMs());
  meta.set_job_id(options.job_id);
  times->Add(Stage::kStore, clock);
  return records;
}

namespace {

// --skip-compute: the first records this process built, re-labelled for every later sample.
class RecordTemplate {
 public:
  bool Fill(const io::CatalogueEntry& entry, const std::string& content_hash,
            store::SampleRecords* records) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!ready_) return false;
    *records = records_;
    records->meta.set_id(entry.id);
    records->meta.set_class_name(entry.class_name);
    records->meta.set_source_path(entry.path.string());
    records->meta.set_content_hash(content_hash);
    records->meta.set_indexed_unix_ms(UnixMs());
    for (auto& f : records->features) f.set_sample_id(entry.id);
    return true;
  }
  void Keep(const store::SampleRecords& records) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!ready_) records_ = records, ready_ = true;
  }

 private:
  std::mutex mutex_;
  bool ready_ = false;
  store::SampleRecords records_;
};

RecordTemplate& Template() {
  static RecordTemplate t;
  return t;
}

}  // namespace

WorkResult IndexSample(const io::CatalogueEntry& entry, int64_t index, const IndexOptions& options,
                       const std::map<std::string, std::string>& known_hashes,
                       store::SampleRecords* records) {
  WorkResult result;
  result.index = index;
  std::string stage = "read";
  try {
    StageClock clock;
    thread_local io::SampleFiles files;  // its buffers reused from sample to sample
    io::ReadSampleFiles(entry.path, entry.id, &files);
    result.times.Add(Stage::kRead, clock);
    clock.Restart();
    result.content_hash = SampleContentHash(files, OptionsFingerprint(options));
    result.times.Add(Stage::kHash, clock);
    if (!options.force) {
      auto it = known_hashes.find(entry.id);
      if (it != known_hashes.end() && it->second == result.content_hash) {
        result.status = WorkStatus::kSkipped;
        return result;
      }
    }
    clock.Restart();
    if (options.skip_compute && Template().Fill(entry, result.content_hash, records)) {
      result.times.Add(Stage::kStore, clock);
      result.status = WorkStatus::kIndexed;
      return result;
    }
    const PhotometricSample sample = io::DecodePhotometricSample(files, entry.id);
    result.times.Add(Stage::kDecode, clock);
    result.pixels = static_cast<int64_t>(sample.width()) * sample.height();
    if (options.mpi_fft_threshold > 0 && result.pixels > options.mpi_fft_threshold &&
        !sample.albedo_only) {
      result.status = WorkStatus::kDeferred;
      return result;
    }
    stage = "reconstruct";
    photometric::ReconstructReport report;
    clock.Restart();
    const Surface surface = photometric::Reconstruct(sample, options.reconstruct, &report);
    const double wall_ms = clock.wall_ms(), cpu_ms = clock.cpu_ms();
    result.times.Add(Stage::kSolve, report.solve_ms, report.solve_cpu_ms);
    result.times.Add(Stage::kIntegrate, std::max(0.0, wall_ms - report.solve_ms),
                     std::max(0.0, cpu_ms - report.solve_cpu_ms));
    stage = "features";
    *records = BuildRecords(entry, sample, surface, report, result.content_hash, options,
                            &result.times);
    if (options.skip_compute) Template().Keep(*records);
    result.status = WorkStatus::kIndexed;
  } catch (const SampleError& e) {
    result.status = WorkStatus::kFailed;
    result.stage = stage;
    result.cause = e.cause();
  } catch (const std::exception& e) {
    result.status = WorkStatus::kFailed;
    result.stage = stage;
    result.cause = e.what();
  }
  return result;
}

}  // namespace textile::index
