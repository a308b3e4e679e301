// textile-reconstruct: photometric samples -> surface directories (docs/formats.md).
//   textile-reconstruct SAMPLE --out DIR            one sample into DIR
//   textile-reconstruct --list manifest.jsonl --out DIR   every entry into DIR/<id>/, and
//                                                   DIR/summary.json; failures recorded, go on
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "indexer/io/catalogue.h"
#include "indexer/core/progress_reporter.h"
#include "indexer/core/timing.h"
#include "indexer/io/diligent_format.h"
#include "indexer/io/npy.h"
#include "indexer/core/sample_error.h"
#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/reconstruct.h"
#include "indexer/io/surface_io.h"
#include "indexer/tools/image_limit_flags.h"
#include "indexer/tools/reconstruct_flags.h"

namespace fs = std::filesystem;
using namespace textile;

namespace {


struct Entry {
  std::string id;
  fs::path path;
};

// Reconstructs one sample into out_dir; returns its summary (throws on failure).
nlohmann::json ReconstructOne(const Entry& entry, const fs::path& out_dir,
                              const photometric::ReconstructOptions& options, bool print) {
  auto start = SteadyClock::now();
  const PhotometricSample sample = io::ReadPhotometricSample(entry.path, entry.id);
  const double read_ms = MsSince(start);
  photometric::ReconstructReport report;
  const Surface surface = photometric::Reconstruct(sample, options, &report);
  start = SteadyClock::now();
  io::WriteSurface(surface, out_dir);
  const double write_ms = MsSince(start);

  nlohmann::json summary = {{"id", entry.id},
                            {"width", surface.width()},
                            {"height", surface.height_px()},
                            {"pixels", report.pixels},
                            {"lights", report.lights},
                            {"has_geometry", surface.has_geometry},
                            {"condition_number", report.condition_number},
                            {"rms_residual", report.rms_residual},
                            {"rejected_fraction", report.rejected_fraction},
                            {"ms", {{"read", read_ms}, {"solve", report.solve_ms},
                                    {"integrate", report.integrate_ms}, {"write", write_ms}}}};
  std::string accuracy;
  if (!report.dropped_images.empty()) {
    std::string names;
    for (int i : report.dropped_images) names += (names.empty() ? "" : ",") + sample.filenames[i];
    accuracy += "; dropped inconsistent images " + names;
    summary["dropped_images"] = names;
  }
  if (!report.estimated_intensities.empty()) {
    nlohmann::json given = nlohmann::json::array(), estimated = nlohmann::json::array();
    double largest = 0;  // the largest relative difference, estimated vs given
    for (int i = 0; i < sample.num_lights(); ++i) {
      const cv::Vec3d g = sample.light_intensities[i], e = report.estimated_intensities[i];
      given.push_back({g[0], g[1], g[2]});
      estimated.push_back({e[0], e[1], e[2]});
      for (int c = 0; c < 3; ++c) largest = std::max(largest, std::abs(e[c] / g[c] - 1));
    }
    summary["light_intensities"] = {{"given", given}, {"estimated", estimated},
                                    {"rounds", report.intensity_rounds},
                                    {"largest_relative_difference", largest}};
    char buffer[128];
    std::snprintf(buffer, sizeof buffer,
                  "; intensities estimated in %d rounds (up to %.1f%% from the given ones)",
                  report.intensity_rounds, 100 * largest);
    accuracy += buffer;
  }
  const fs::path gt = fs::is_directory(entry.path) ? entry.path / "normal_gt.npy" : fs::path();
  if (!gt.empty() && fs::exists(gt) && surface.has_geometry) {
    const cv::Mat reference = io::ReadNpy(gt);
    if (reference.size() == surface.normal.size() && reference.channels() == 3) {
      const double error = photometric::MeanAngularErrorDeg(surface.normal, reference, sample.mask);
      summary["mean_angular_error_deg"] = error;
      char buffer[96];
      std::snprintf(buffer, sizeof buffer, ", mean angular error %.2f deg vs normal_gt.npy", error);
      accuracy += buffer;
    }
  }
  if (print) {
    std::printf("%s: %dx%d, %d pixels, %d lights, %s/%s, condition %.2f, rms residual %.4g, "
                "rejected %.1f%%; read %.0f ms, solve %.1f ms, integrate %.1f ms, write %.0f ms%s\n",
                entry.id.c_str(), surface.width(), surface.height_px(), report.pixels, report.lights,
                surface.has_geometry ? photometric::ToString(options.ps.method).c_str() : "albedo-only",
                surface.has_geometry ? photometric::ToString(options.integrator).c_str() : "-",
                report.condition_number, report.rms_residual, 100 * report.rejected_fraction, read_ms,
                report.solve_ms, report.integrate_ms, write_ms, accuracy.c_str());
    std::fflush(stdout);
  }
  return summary;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reconstruct albedo, normals, gradients and height from photometric samples "
               "(DiLiGenT-format directories, or plain images as albedo-only samples)."};
  std::string sample_path, list, out_dir, id;
  photometric::ReconstructOptions options;
  auto* sample_option = app.add_option("SAMPLE", sample_path, "sample directory or image file");
  app.add_option("--list", list, "a catalogue manifest.jsonl: reconstruct every entry into OUT/<id>/")
      ->excludes(sample_option);
  app.add_option("--out", out_dir, "output directory")->required();
  tools::AddReconstructFlags(app, &options);
  tools::AddImageLimitFlags(app);
  app.add_option("--id", id, "sample id used in messages (default: the path's name)");
  CLI11_PARSE(app, argc, argv);
  if (sample_path.empty() && list.empty()) {
    std::fprintf(stderr, "textile-reconstruct: error: give a SAMPLE or --list manifest.jsonl\n");
    return 2;
  }

  if (!sample_path.empty()) {
    const fs::path path = fs::path(sample_path);
    if (id.empty())
      id = path.filename().empty() ? path.parent_path().filename().string() : path.filename().string();
    try {
      ReconstructOne({id, path}, out_dir, options, true);
      return 0;
    } catch (const SampleError& e) {
      std::fprintf(stderr, "textile-reconstruct: error: %s\n", e.what());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "textile-reconstruct: error: sample '%s': %s\n", id.c_str(), e.what());
    }
    return 1;
  }

  nlohmann::json failures = nlohmann::json::array(), samples = nlohmann::json::array();
  std::vector<Entry> entries;
  try {
    const io::Catalogue catalogue = io::ReadCatalogue(list);
    for (const io::CatalogueEntry& entry : catalogue.entries) entries.push_back({entry.id, entry.path});
    for (const io::CatalogueIssue& issue : catalogue.issues) {
      failures.push_back({{"line", issue.line}, {"id", issue.sample}, {"cause", issue.cause}});
      std::fprintf(stderr, "textile-reconstruct: %s line %d: %s\n", list.c_str(), issue.line,
                   issue.cause.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textile-reconstruct: error: %s\n", e.what());
    return 1;
  }
  const auto start = SteadyClock::now();
  ProgressReporter progress("textile-reconstruct", static_cast<int64_t>(entries.size()));
  for (size_t i = 0; i < entries.size(); ++i) {
    bool failed = false;
    try {
      std::printf("[%zu/%zu] ", i + 1, entries.size());
      samples.push_back(ReconstructOne(entries[i], fs::path(out_dir) / entries[i].id, options, true));
    } catch (const std::exception& e) {
      const auto* sample_error = dynamic_cast<const SampleError*>(&e);
      const std::string cause = sample_error ? sample_error->cause() : e.what();
      std::printf("%s: FAILED: %s\n", entries[i].id.c_str(), cause.c_str());
      failures.push_back({{"id", entries[i].id}, {"cause", cause}});
      failed = true;
    }
    progress.Add(failed);
    progress.MaybePrint();
  }
  progress.PrintNow();
  const nlohmann::json summary = {{"manifest", list},
                                  {"method", photometric::ToString(options.ps.method)},
                                  {"integration", photometric::ToString(options.integrator)},
                                  {"estimate_intensities", options.estimate_intensities},
                                  {"samples", samples.size()},
                                  {"failed", failures.size()},
                                  {"seconds", MsSince(start) / 1000},
                                  {"results", samples},
                                  {"failures", failures}};
  fs::create_directories(out_dir);
  std::ofstream(fs::path(out_dir) / "summary.json") << summary.dump(2) << "\n";
  std::printf("textile-reconstruct: %zu reconstructed, %zu failed in %.1f s; summary in %s\n",
              samples.size(), failures.size(), MsSince(start) / 1000,
              (fs::path(out_dir) / "summary.json").c_str());
  return failures.empty() ? 0 : 1;
}
