// textile-reconstruct: one photometric sample -> the SPEC §1 surface maps.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "indexer/core/npy.h"
#include "indexer/core/sample_error.h"
#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/reconstruct.h"
#include "indexer/photometric/surface_writer.h"

namespace fs = std::filesystem;
using namespace textile;

int main(int argc, char** argv) {
  CLI::App app{"Reconstruct albedo, normals, gradients and height from a photometric sample "
               "(DiLiGenT-format directory, or a plain image as an albedo-only sample)."};
  std::string sample_path, out_dir, method = "ls", integrate = "fc", id;
  double max_condition = 1e3;
  app.add_option("SAMPLE", sample_path, "sample directory or image file")->required();
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_option("--method", method, "photometric stereo: ls (Woodham least squares) or robust "
                                     "(rejects shadowed/specular observations, N >= 4)")
      ->check(CLI::IsMember({"ls", "robust"}))
      ->capture_default_str();
  app.add_option("--integrate", integrate, "integration: fc (Frankot-Chellappa, periodic) or dct "
                                           "(Poisson, Neumann boundary)")
      ->check(CLI::IsMember({"fc", "dct"}))
      ->capture_default_str();
  app.add_option("--max-condition", max_condition,
                 "refuse light sets whose condition number exceeds this")
      ->capture_default_str();
  app.add_option("--id", id, "sample id used in messages (default: the path's name)");
  CLI11_PARSE(app, argc, argv);

  const fs::path path = fs::path(sample_path);
  if (id.empty()) id = path.filename().empty() ? path.parent_path().filename().string()
                                               : path.filename().string();
  try {
    auto start = std::chrono::steady_clock::now();
    const PhotometricSample sample = ReadPhotometricSample(path, id);
    const double read_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

    photometric::ReconstructOptions options;
    options.ps.method = photometric::ParsePsMethod(method);
    options.ps.max_condition_number = max_condition;
    options.integrator = photometric::ParseIntegrator(integrate);
    photometric::ReconstructReport report;
    const Surface surface = photometric::Reconstruct(sample, options, &report);

    start = std::chrono::steady_clock::now();
    fs::create_directories(out_dir);
    photometric::WriteSurface(surface, out_dir);
    const double write_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

    std::string accuracy;
    for (const char* gt_name : {"normal_gt.npy"}) {
      const fs::path gt = fs::is_directory(path) ? path / gt_name : fs::path();
      if (!gt.empty() && fs::exists(gt) && surface.has_geometry) {
        const cv::Mat reference = ReadNpy(gt);
        if (reference.size() == surface.normal.size() && reference.channels() == 3) {
          char buffer[96];
          std::snprintf(buffer, sizeof buffer, ", mean angular error %.2f deg vs %s",
                        photometric::MeanAngularErrorDeg(surface.normal, reference, sample.mask),
                        gt_name);
          accuracy = buffer;
        }
      }
    }
    std::printf("%s: %dx%d, %d pixels, %d lights, %s/%s, condition %.2f, rms residual %.4g, "
                "rejected %.1f%%; read %.0f ms, solve %.1f ms, integrate %.1f ms, write %.0f ms%s\n",
                id.c_str(), surface.width(), surface.height_px(), report.pixels, report.lights,
                surface.has_geometry ? method.c_str() : "albedo-only",
                surface.has_geometry ? integrate.c_str() : "-", report.condition_number,
                report.rms_residual, 100 * report.rejected_fraction, read_ms, report.solve_ms,
                report.integrate_ms, write_ms, accuracy.c_str());
    return 0;
  } catch (const SampleError& e) {
    std::fprintf(stderr, "textile-reconstruct: error: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textile-reconstruct: error: sample '%s': %s\n", id.c_str(), e.what());
  }
  return 1;
}
