#include "indexer/synth/catalogue_writer.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "indexer/synth/sample_writer.h"
#include "indexer/synth/textile_spec.h"

namespace textile::synth {
namespace fs = std::filesystem;
namespace {

// Salts that separate the random streams derived from the catalogue seed.
constexpr std::uint64_t kClassSalt = 0xc1a55;
constexpr std::uint64_t kRotationSalt = 0x407a7e;
constexpr std::uint64_t kNoiseSalt = 0x9015e;
constexpr std::uint64_t kIntensitySalt = 0x11647;

void Validate(const CatalogueOptions& o) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(o.width >= 8 && o.height >= 8, "size " + std::to_string(o.width) + "x" +
                                             std::to_string(o.height) +
                                             " is below the minimum of 8x8");
  require(o.classes >= 0, "the number of classes must be >= 1");
  require(o.random_rotations >= 0 && o.repeats >= 1, "random rotations must be >= 0, repeats >= 1");
  require(!o.rotations.empty() || o.random_rotations > 0,
          "no rotations: give a list or a random count");
  require(!o.lights.empty(), "no lights");
  require(o.render.noise_sigma >= 0 && o.render.noise_sigma < 1, "noise sigma must be in [0, 1)");
  require(o.render.specular >= 0, "specular k_s must be >= 0");
  require(o.render.albedo_scale > 0, "albedo scale must be > 0");
}

std::string Pad(int value, int digits) {
  std::string s = std::to_string(value);
  return std::string(std::max<int>(0, digits - static_cast<int>(s.size())), '0') + s;
}

}  // namespace

CatalogueOptions DefaultCatalogueOptions() {
  CatalogueOptions o;
  o.seed = 1;
  o.width = o.height = 128;
  o.weaves = {Weave::kPlain,   Weave::kTwill22,     Weave::kSatin5,
              Weave::kBasket2, Weave::kHerringbone, Weave::kHoundstooth};
  o.classes = 6;
  o.rotations = {0, 30};
  o.random_rotations = 1;
  o.lights = RingLights(4, 50);  // 50 deg: some cast shadows in the gaps, as in real captures
  o.render.noise_sigma = 0.002;
  o.render.cast_shadows = true;
  o.periodic = true;  // rotation-0 captures tile exactly, for FFT integration
  return o;
}

TextileSpec CatalogueClassSpec(const CatalogueOptions& options, int index) {
  const std::vector<Weave>& weaves = options.weaves.empty() ? AllWeaves() : options.weaves;
  // Dominant colours step through the palette by a stride coprime to its 12 entries, so up to
  // 12 classes never share one; the offset follows the seed.
  const int main_colour = static_cast<int>(HashCombine(options.seed, kClassSalt) % 12) + 5 * index;
  const TextileSpec spec =
      RandomTextileSpec(weaves[index % weaves.size()],
                        HashCombine(HashCombine(options.seed, kClassSalt), index), main_colour);
  return options.periodic ? FitToTile(spec, options.width, options.height) : spec;
}

std::string CatalogueClassName(const CatalogueOptions& options, int index) {
  const std::vector<Weave>& weaves = options.weaves.empty() ? AllWeaves() : options.weaves;
  return "c" + Pad(index, 2) + "_" + ToString(weaves[index % weaves.size()]);
}

CatalogueSummary GenerateCatalogue(const fs::path& dir, const CatalogueOptions& options,
                                   const CatalogueProgress& progress) {
  Validate(options);
  const auto start = std::chrono::steady_clock::now();
  const int classes =
      options.classes > 0
          ? options.classes
          : static_cast<int>((options.weaves.empty() ? AllWeaves() : options.weaves).size());
  const int per_class =
      (static_cast<int>(options.rotations.size()) + options.random_rotations) * options.repeats;
  const int total = classes * per_class;
  fs::create_directories(dir);

  CatalogueSummary summary;
  summary.classes = classes;
  for (int k = 0; k < classes; ++k) {
    const TextileSpec spec = CatalogueClassSpec(options, k);
    const std::string class_name = CatalogueClassName(options, k);
    std::vector<double> rotations = options.rotations;
    cv::RNG rotation_rng(HashCombine(HashCombine(options.seed, kRotationSalt), k));
    for (int r = 0; r < options.random_rotations; ++r)
      rotations.push_back(rotation_rng.uniform(0.0, 360.0));

    int capture = 0;
    for (double rotation : rotations) {
      const auto t0 = std::chrono::steady_clock::now();
      const GroundTruth truth =
          GenerateSurface(spec, options.width, options.height, rotation, options.surface);
      for (int rep = 0; rep < options.repeats; ++rep, ++capture) {
        const auto t1 = std::chrono::steady_clock::now();
        const std::uint64_t sample_seed = HashCombine(HashCombine(options.seed, k), capture);
        std::vector<Light> lights = options.lights;
        if (options.random_intensities) {
          cv::RNG rng(HashCombine(sample_seed, kIntensitySalt));
          RandomiseIntensities(&lights, &rng);
        }
        RenderOptions render = options.render;
        render.noise_seed = HashCombine(sample_seed, kNoiseSalt);
        RenderStats stats;
        const std::vector<cv::Mat> images = RenderCaptures(truth, lights, render, &stats);

        CatalogueEntry entry;
        entry.id = class_name + "_r" + Pad(capture, 2);
        entry.path = class_name + "/r" + Pad(capture, 2);
        entry.class_name = class_name;
        entry.rotation_deg = rotation;
        entry.saturated_fraction = stats.max_saturated_fraction();
        for (double s : stats.shadowed_fraction)
          entry.shadowed_fraction += s / stats.shadowed_fraction.size();

        nlohmann::json parameters = {
            {"id", entry.id},
            {"class", class_name},
            {"catalogue_seed", options.seed},
            {"capture", capture},
            {"repeat", rep},
            {"textile", ToJson(spec)},
            {"supersampling", options.surface.supersampling},
            {"psf_sigma", options.surface.psf_sigma},
            {"random_intensities", options.random_intensities},
            {"saturated_fraction", entry.saturated_fraction},
        };
        WriteSample(dir / entry.path, truth, lights, images, render, parameters);
        // The surface is shared by the repeats; charge it to the first.
        entry.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - (rep == 0 ? t0 : t1))
                .count();
        summary.entries.push_back(entry);
        if (progress) progress(static_cast<int>(summary.entries.size()) - 1, total, entry);
      }
    }
  }

  std::ofstream manifest(dir / "manifest.jsonl", std::ios::binary);
  for (const CatalogueEntry& e : summary.entries)
    manifest << nlohmann::json{{"id", e.id}, {"path", e.path}, {"class", e.class_name}}.dump()
             << "\n";
  if (!manifest) throw std::runtime_error("cannot write " + (dir / "manifest.jsonl").string());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace textile::synth
