// textile-features: feature vectors of samples as JSON Lines (SPEC §3; README "Texture features").
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "indexer/io/catalogue.h"
#include "indexer/core/sample_error.h"
#include "indexer/core/timing.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/feature_json.h"
#include "indexer/features/filter_drawing.h"
#include "indexer/photometric/surface_from_path.h"

namespace fs = std::filesystem;
using namespace textile;
using namespace textile::features;

namespace {

struct Input {
  std::string id;
  fs::path path;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Texture feature vectors (ten methods x albedo/normal/gradient) as JSON Lines"};
  std::vector<std::string> samples;
  std::string manifest, out_path, draw_dir;
  std::vector<std::string> data_names, method_names;
  bool with_raw = false, no_window = false;
  app.add_option("samples", samples, "sample directories or image files (id = file stem)");
  app.add_option("--list", manifest, "manifest.jsonl of {\"id\",\"path\",\"class\"}");
  app.add_option("--out", out_path, "output .jsonl (default: stdout)");
  app.add_option("--data", data_names, "data types (albedo normal gradient; default all)");
  app.add_option("--methods", method_names, "methods (default all ten)");
  app.add_flag("--raw", with_raw, "also write the raw energies / counts");
  app.add_flag("--no-window", no_window, "no circular window before the FFT (thesis)");
  app.add_option("--draw-filters", draw_dir, "write one PNG per filter bank into DIR");
  std::string ps_method = "robust", integrate = "fc";
  app.add_option("--method", ps_method, "photometric stereo for photometric directories")
      ->check(CLI::IsMember({"ls", "robust"}))
      ->capture_default_str();
  app.add_option("--integrate", integrate, "integration for photometric directories")
      ->check(CLI::IsMember({"fc", "dct"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::vector<DataType> data_types(kAllDataTypes.begin(), kAllDataTypes.end());
  std::vector<Method> methods(kAllMethods.begin(), kAllMethods.end());
  try {
    if (!data_names.empty()) {
      data_types.clear();
      for (const auto& n : data_names) data_types.push_back(ParseDataType(n));
    }
    if (!method_names.empty()) {
      methods.clear();
      for (const auto& n : method_names) methods.push_back(ParseMethod(n));
    }
  } catch (const std::exception& e) {
    std::cerr << "textile-features: " << e.what() << "\n";
    return 2;
  }
  if (!draw_dir.empty()) {
    for (const fs::path& p : DrawFilterBanks(draw_dir)) std::cerr << "wrote " << p.string() << "\n";
  }

  std::vector<std::string> errors;
  std::vector<Input> inputs;
  for (const std::string& s : samples) {
    fs::path p = fs::path(s).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "dir/"
    inputs.push_back({p.stem().string(), s});
  }
  if (!manifest.empty()) {
    try {
      const io::Catalogue catalogue = io::ReadCatalogue(manifest);
      for (const io::CatalogueEntry& entry : catalogue.entries) inputs.push_back({entry.id, entry.path});
      for (const io::CatalogueIssue& issue : catalogue.issues)
        errors.push_back(manifest + " line " + std::to_string(issue.line) + ": " +
                         (issue.sample.empty() ? "" : "sample '" + issue.sample + "': ") + issue.cause);
    } catch (const std::exception& e) {
      errors.push_back(e.what());
    }
  }
  if (inputs.empty() && draw_dir.empty() && errors.empty()) {
    std::cerr << app.help();
    return 2;
  }

  std::ofstream file;
  if (!out_path.empty()) {
    file.open(out_path);
    if (!file) {
      std::cerr << "textile-features: cannot write " << out_path << "\n";
      return 2;
    }
  }
  std::ostream& out = out_path.empty() ? std::cout : file;
  ExtractorOptions options;
  if (no_window) options.window = Window::kNone;
  const FeatureExtractor extractor(options);
  photometric::ReconstructOptions reconstruct;
  reconstruct.ps.method = photometric::ParsePsMethod(ps_method);
  reconstruct.integrator = photometric::ParseIntegrator(integrate);
  int written = 0;
  const auto start = SteadyClock::now();
  auto last_progress = start;
  for (size_t done = 0; done < inputs.size(); ++done) {
    const Input& input = inputs[done];
    try {
      const Surface surface = photometric::SurfaceFromPath(input.path, input.id, reconstruct);
      for (const FeatureVector& fv : extractor.Extract(surface, data_types, methods)) {
        out << ToJson(fv, with_raw).dump() << "\n";
        ++written;
      }
    } catch (const SampleError& e) {
      errors.push_back(e.what());
    } catch (const std::exception& e) {
      errors.push_back("sample '" + input.id + "': " + e.what());
    }
    if (!errors.empty() && errors.back().find(input.id) != std::string::npos) {
      std::cerr << "textile-features: error: " << errors.back() << "\n";
    }
    // Progress at most once a second on long lists: samples done, rate, ETA, errors.
    if (MsSince(last_progress) > 1000 || (done + 1 == inputs.size() && inputs.size() > 1)) {
      last_progress = SteadyClock::now();
      const double rate = (done + 1) / std::max(MsSince(start) / 1000, 1e-9);
      char line[160];
      std::snprintf(line, sizeof line, "textile-features: %zu/%zu samples, %.1f samples/s, ETA %.0f s, %zu errors\n",
                    done + 1, inputs.size(), rate, (inputs.size() - done - 1) / rate, errors.size());
      std::cerr << line;
    }
  }
  out.flush();
  std::cerr << "textile-features: " << inputs.size() << " samples, " << written << " vectors, "
            << errors.size() << " errors\n";
  return errors.empty() ? 0 : 1;
}
