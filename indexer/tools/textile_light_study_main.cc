// textile-light-study: accuracy against cost as the number of lights grows, per method, on
// samples with ground truth (DiLiGenT normal_gt.npy, textile-synth). Answers "how few lights
// does this material need?" and charts speed against accuracy.
//   textile-light-study SAMPLE... --out DIR [--counts 3,4,6,...] [--repeats 3]
// writes DIR/light_study.csv, DIR/light_study_error.png, DIR/light_study_speed.png.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <CLI/CLI.hpp>

#include "indexer/core/gnuplot_chart.h"
#include "indexer/core/progress_reporter.h"
#include "indexer/io/diligent_format.h"
#include "indexer/io/npy.h"
#include "indexer/core/timing.h"
#include "indexer/core/sample_error.h"
#include "indexer/photometric/light_subset.h"
#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/photometric_stereo.h"

namespace fs = std::filesystem;
using namespace textile;

int main(int argc, char** argv) {
  CLI::App app{"Mean angular error and solve time against the number of lights (evenly spread "
               "subsets) for ls and robust photometric stereo, on samples with normal_gt.npy."};
  std::vector<std::string> samples;
  std::vector<int> counts = {3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96};
  std::string out_dir;
  int repeats = 3;
  app.add_option("SAMPLE", samples, "sample directories with normal_gt.npy")->required();
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_option("--counts", counts, "light counts to try (capped at the sample's)")->delimiter(',');
  app.add_option("--repeats", repeats, "timing repeats (the fastest is kept)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  fs::create_directories(out_dir);

  std::ofstream csv(fs::path(out_dir) / "light_study.csv");
  csv << "sample,method,lights,condition_number,mean_angular_error_deg,solve_ms\n";
  Chart error_chart{"Mean angular error against number of lights (evenly spread subsets)",
                    "lights (count, log scale)", "mean angular error (deg)", true};
  Chart speed_chart{"Accuracy against solve time (each point: a light count)",
                    "solve time (ms, log scale, fastest of the repeats)", "mean angular error (deg)",
                    true};
  int colour = 0;
  ProgressReporter progress("textile-light-study", static_cast<int64_t>(samples.size()));
  for (const std::string& path : samples) {
    const std::string id = fs::path(path).filename().empty() ? fs::path(path).parent_path().filename().string()
                                                             : fs::path(path).filename().string();
    try {
      const PhotometricSample sample = io::ReadPhotometricSample(path, id);
      const cv::Mat gt = io::ReadNpy(fs::path(path) / "normal_gt.npy");
      for (photometric::PsMethod method : photometric::kPsMethodNames.Values()) {
        ChartSeries error{.name = id + " " + photometric::ToString(method), .colour = colour++};
        ChartSeries speed = error;
        for (int count : counts) {
          if (count > sample.num_lights()) continue;
          if (method == photometric::PsMethod::kRobust && count < 4) continue;
          const PhotometricSample subset = photometric::SelectLights(
              sample, photometric::SpreadLightSubset(sample.light_directions, count));
          photometric::PsOptions options;
          options.method = method;
          double best_ms = 1e300;
          photometric::PsResult result;
          for (int r = 0; r < std::max(repeats, 1); ++r) {
            const auto start = SteadyClock::now();
            result = photometric::SolvePhotometricStereo(subset, options);
            best_ms = std::min(best_ms, std::chrono::duration<double, std::milli>(
                                            SteadyClock::now() - start).count());
          }
          const double error_deg = photometric::MeanAngularErrorDeg(result.normal, gt, sample.mask);
          csv << id << "," << photometric::ToString(method) << "," << count << "," << result.condition_number
              << "," << error_deg << "," << best_ms << "\n";
          std::printf("%-12s %-6s %3d lights: condition %6.2f, error %6.2f deg, solve %8.1f ms\n", id.c_str(),
                      photometric::ToString(method).c_str(), count, result.condition_number, error_deg, best_ms);
          std::fflush(stdout);
          error.x.push_back(count);
          error.y.push_back(error_deg);
          speed.x.push_back(best_ms);
          speed.y.push_back(error_deg);
        }
        error_chart.series.push_back(error);
        speed_chart.series.push_back(speed);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "textile-light-study: error: %s\n", e.what());
      return 1;
    }
    progress.Add();
    progress.PrintNow();  // a sample takes seconds to minutes (96 lights x 11 counts x repeats)
  }
  try {
    WriteChart(error_chart, fs::path(out_dir) / "light_study_error.png");
    WriteChart(speed_chart, fs::path(out_dir) / "light_study_speed.png");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textile-light-study: error: %s\n", e.what());
    return 1;
  }
  std::printf("textile-light-study: wrote %s/light_study.csv, light_study_error.png, light_study_speed.png\n",
              out_dir.c_str());
  return 0;
}
