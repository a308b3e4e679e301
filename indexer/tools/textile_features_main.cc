// textile-features: feature vectors of samples as JSON Lines (docs/formats.md, "Feature vectors as
// JSON").
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "indexer/io/catalogue.h"
#include "indexer/core/progress_reporter.h"
#include "indexer/core/sample_error.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/feature_json.h"
#include "indexer/features/filter_drawing.h"
#include "indexer/features/method_registry.h"
#include "indexer/photometric/surface_from_path.h"
#include "indexer/tools/image_limit_flags.h"
#include "indexer/tools/reconstruct_flags.h"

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
  CLI::App app{"Texture feature vectors (every method x albedo/normal/gradient) as JSON Lines"};
  std::vector<std::string> samples;
  std::string manifest, out_path, draw_dir;
  std::vector<std::string> data_names, method_names;
  bool with_raw = false, no_window = false;
  app.add_option("samples", samples, "sample directories or image files (id = file stem)");
  app.add_option("--list", manifest, "manifest.jsonl of {\"id\",\"path\",\"class\"}");
  app.add_option("--out", out_path, "output .jsonl (default: stdout)");
  app.add_option("--data", data_names, "data types (default all): " + kDataTypeNames.Joined(" "))
      ->check(CLI::IsMember(kDataTypeNames.Names()));
  app.add_option("--methods", method_names,
                 "feature methods (default all): " + kMethodNames.Joined(" "))
      ->check(CLI::IsMember(kMethodNames.Names()));
  app.add_flag("--raw", with_raw, "also write the raw energies / counts");
  app.add_flag("--no-window", no_window, "no circular window before the FFT (thesis)");
  app.add_option("--draw-filters", draw_dir, "write one PNG per filter bank into DIR");
  photometric::ReconstructOptions reconstruct;  // for photometric directories
  tools::AddReconstructFlags(app, &reconstruct);
  tools::AddImageLimitFlags(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // usage errors exit 2, as a bad --list does
  }

  std::vector<DataType> data_types(kAllDataTypes.begin(), kAllDataTypes.end());
  std::vector<Method> methods(kAllMethods.begin(), kAllMethods.end());
  if (!data_names.empty()) {
    data_types.clear();
    for (const auto& n : data_names) data_types.push_back(ParseDataType(n));
  }
  if (!method_names.empty()) {
    methods.clear();
    for (const auto& n : method_names) methods.push_back(ParseMethod(n));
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
  int written = 0;
  ProgressReporter progress("textile-features", static_cast<int64_t>(inputs.size()));
  for (const Input& input : inputs) {
    bool failed = true;
    try {
      const Surface surface = photometric::SurfaceFromPath(input.path, input.id, reconstruct);
      for (const FeatureVector& fv : extractor.Extract(surface, data_types, methods)) {
        out << ToJson(fv, with_raw).dump() << "\n";
        ++written;
      }
      failed = false;
    } catch (const SampleError& e) {
      errors.push_back(e.what());
    } catch (const std::exception& e) {
      errors.push_back("sample '" + input.id + "': " + e.what());
    }
    if (failed) std::cerr << "textile-features: error: " << errors.back() << "\n";
    progress.Add(failed);
    progress.MaybePrint();  // at most once a second on long lists
  }
  if (inputs.size() > 1) progress.PrintNow();
  out.flush();
  std::cerr << "textile-features: " << inputs.size() << " samples, " << written << " vectors, "
            << errors.size() << " errors\n";
  return errors.empty() ? 0 : 1;
}
