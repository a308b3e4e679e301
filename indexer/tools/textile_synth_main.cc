// textile-synth: writes a synthetic catalogue of woven textiles captured by photometric stereo
// (DiLiGenT-format sample directories with ground truth, plus manifest.jsonl). See --help.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "indexer/core/parse_number.h"
#include "indexer/core/progress_reporter.h"
#include "indexer/synth/calibration_renderer.h"
#include "indexer/synth/catalogue_writer.h"
#include "indexer/synth/lights.h"
#include "indexer/synth/textile_spec.h"
#include "indexer/synth/weave_pattern.h"

namespace {

using namespace textile::synth;

// "256" or "320x240" -> width, height.
void ParseSize(const std::string& text, int* width, int* height) {
  const auto x = text.find_first_of("xX");
  auto number = [&](const std::string& s) {
    const std::optional<int> v = textile::ParseInt(s);
    if (!v) throw std::invalid_argument("--size '" + text + "': expected N or WxH (e.g. 256 or 320x240)");
    return *v;
  };
  if (x == std::string::npos) {
    *width = *height = number(text);
  } else {
    *width = number(text.substr(0, x));
    *height = number(text.substr(x + 1));
  }
  if (*width < 8 || *height < 8)
    throw std::invalid_argument("--size '" + text + "': the minimum size is 8 (8x8)");
}

std::vector<double> ParseRotations(const std::string& text) {
  std::vector<double> out;
  for (const std::string& item : textile::SplitFields(text, ',')) {
    const std::optional<double> v = textile::ParseFiniteDouble(item);
    if (!v) throw std::invalid_argument("--rotations: '" + item + "' is not a number of degrees");
    out.push_back(*v);
  }
  if (out.empty()) throw std::invalid_argument("--rotations: empty list");
  return out;
}

// The calibration captures of the catalogue's lights (with --random-intensities, one draw of
// their own: a rig's LEDs, whose brightness calibration finds).
void WriteCalibration(const std::string& out, const CatalogueOptions& options, int size) {
  cv::RNG rng(HashCombine(options.seed, 0xca11b));
  std::vector<Light> lights = options.lights;
  if (options.random_intensities) RandomiseIntensities(&lights, &rng);
  SphereScene scene;
  scene.width = scene.height = size;
  scene.radius = 0.4 * size;
  scene.cx = 0.5 * size + rng.uniform(-0.06, 0.06) * size;
  scene.cy = 0.5 * size + rng.uniform(-0.06, 0.06) * size;
  scene.noise_sigma = options.render.noise_sigma;
  scene.noise_seed = HashCombine(options.seed, 0xca11c);
  const std::filesystem::path dir = std::filesystem::path(out) / "calibration";
  WriteCalibrationCaptures(dir, lights, scene);
  std::printf("textile-synth: wrote calibration captures of %zu lights (%dx%d, sphere at "
              "(%.1f, %.1f) radius %.1f px) to %s\n",
              lights.size(), size, size, scene.cx, scene.cy, scene.radius, dir.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "textile-synth: procedural woven textiles rendered as photometric-stereo captures.\n"
      "Writes OUT/manifest.jsonl and one DiLiGenT-format directory per sample (16-bit RGB PNGs,\n"
      "light_directions.txt, light_intensities.txt, mask.png, normal_gt.npy, albedo_gt.npy,\n"
      "height_gt.npy, synth.json). A class is one textile; its samples are captures of it at\n"
      "different physical rotations. Output is byte-identical for the same arguments."};
  app.get_formatter()->column_width(34);

  std::string out, size = "256", weaves_text, rotations_text, tilt_slant, light_vectors, light_file;
  std::string specular_model = "blinn-phong";
  std::uint64_t seed = 1;
  int classes = 0, random_rotations = 0, repeats = 1, num_lights = 3, supersampling = 2;
  double slant = 45, noise = 0, full_well = 0, specular = 0, shininess = 40, roughness = 0.3;
  double albedo_scale = 1, psf = 0.7;
  bool shadows = true, random_intensities = false, default_catalogue = false, quiet = false;
  bool periodic = false, calibration = false, calibration_only = false;
  int calibration_size = 512;

  app.add_option("--out", out, "Output catalogue directory (created)")
      ->required()
      ->type_name("DIR");
  app.add_option("--seed", seed, "Random seed: textiles, random rotations, noise (default 1)")
      ->type_name("N");
  app.add_option("--size", size, "Image size N (square) or WxH, at least 8 (default 256)")
      ->type_name("N|WxH");
  app.add_option(
         "--weaves", weaves_text,
         "Comma-separated weaves, cycled over the classes (default: all): " + kWeaveNames.Joined())
      ->type_name("LIST");
  app.add_option("--classes", classes, "Number of distinct textiles (default: one per weave)")
      ->type_name("N")
      ->check(CLI::PositiveNumber);
  app.add_option("--rotations", rotations_text,
                 "Comma-separated rotations in degrees, counter-clockwise, "
                 "one capture each per textile (default 0)")
      ->type_name("LIST");
  app.add_option("--random-rotations", random_rotations,
                 "Add K captures per textile at uniform random rotations")
      ->type_name("K")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--repeats", repeats, "Noise realisations per rotation (default 1)")
      ->type_name("R")
      ->check(CLI::PositiveNumber);
  auto* lights_opt = app.add_option("--lights", num_lights,
                                    "N lights evenly spaced in tilt at --slant (default 3)")
                         ->type_name("N")
                         ->check(CLI::PositiveNumber);
  auto* ts_opt = app.add_option("--tilt-slant", tilt_slant,
                                "Explicit lights as tilt,slant pairs in degrees: "
                                "\"t,s;t,s;...\"")
                     ->type_name("LIST");
  auto* vec_opt = app.add_option("--light-vectors", light_vectors,
                                 "Explicit light vectors \"x,y,z;x,y,z;...\" "
                                 "(normalised; z > 0)")
                      ->type_name("LIST");
  auto* file_opt = app.add_option("--light-file", light_file,
                                  "DiLiGenT light_directions.txt (intensities from a "
                                  "light_intensities.txt beside it)")
                       ->type_name("PATH");
  lights_opt->excludes(ts_opt)->excludes(vec_opt)->excludes(file_opt);
  ts_opt->excludes(vec_opt)->excludes(file_opt);
  vec_opt->excludes(file_opt);
  app.add_option("--slant", slant, "Slant of the --lights ring in degrees, in (0, 90) (default 45)")
      ->type_name("DEG");
  app.add_option("--noise", noise,
                 "Gaussian sensor noise sigma, fraction of full scale (default 0)")
      ->type_name("SIGMA");
  app.add_option("--shot-noise", full_well,
                 "Add shot noise for this full-well capacity in electrons (default 0: off)")
      ->type_name("E")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--shadows,!--no-shadows", shadows, "Cast shadows on or off (default on)");
  app.add_option("--specular", specular, "Specular coefficient k_s (default 0: Lambertian only)")
      ->type_name("K_S");
  app.add_option("--specular-model", specular_model,
                 kSpecularModelNames.Joined(" or ") + " (default blinn-phong)")
      ->type_name("NAME");
  app.add_option("--shininess", shininess, "Blinn-Phong exponent (default 40)")->type_name("X");
  app.add_option("--roughness", roughness, "Torrance-Sparrow Beckmann roughness (default 0.3)")
      ->type_name("M");
  app.add_option("--albedo-scale", albedo_scale,
                 "Multiply albedo by S so that images do not saturate (default 1)")
      ->type_name("S");
  app.add_flag("--random-intensities", random_intensities,
               "Random per-light RGB intensities in [0.8, 1.2] (written to light_intensities.txt)");
  app.add_option("--supersampling", supersampling, "Sub-samples per pixel and axis (default 2)")
      ->type_name("N")
      ->check(CLI::Range(1, 8));
  app.add_option(
         "--psf", psf,
         "Camera PSF sigma in pixels, applied to all ground-truth maps (default 0.7; 0: off)")
      ->type_name("SIGMA")
      ->check(CLI::Range(0.0, 4.0));
  app.add_flag(
      "--periodic", periodic,
      "Fit yarn spacings to the tile so that rotation-0 captures repeat exactly (FFT tests)");
  app.add_flag(
      "--default-catalogue", default_catalogue,
      "The embedded default catalogue: 6 textiles x rotations 0, 30 and one random = 18 samples, "
      "128x128, 4 lights at slant 50, noise 0.002, shadows on; options given explicitly override "
      "it");
  app.add_flag("--calibration", calibration,
               "Also render the rig's calibration captures under the same lights: "
               "OUT/calibration/chrome and OUT/calibration/matte (mirror and matte spheres, "
               "off-centre by the seed, with --noise), the true light_directions.txt, "
               "light_intensities.txt and scene.json beside them (textile-calibrate reads them)");
  app.add_flag("--calibration-only", calibration_only,
               "Render the calibration captures only, no catalogue");
  app.add_option("--calibration-size", calibration_size,
                 "Calibration image size N (square, default 512)")
      ->type_name("N")
      ->check(CLI::Range(64, 4096));
  app.add_flag("-q,--quiet", quiet, "No progress lines");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    CatalogueOptions options = default_catalogue ? DefaultCatalogueOptions() : CatalogueOptions{};
    auto given = [&](const char* name) { return app.count(name) > 0; };
    options.seed = seed;
    if (!default_catalogue || given("--size")) ParseSize(size, &options.width, &options.height);
    if (given("--weaves")) {
      options.weaves.clear();
      for (const std::string& name : textile::SplitFields(weaves_text, ','))
        options.weaves.push_back(ParseWeave(name));
      if (options.weaves.empty()) throw std::invalid_argument("--weaves: empty list");
    }
    if (given("--classes")) options.classes = classes;
    if (given("--rotations")) {
      options.rotations = ParseRotations(rotations_text);
      if (default_catalogue && !given("--random-rotations")) options.random_rotations = 0;
    }
    if (given("--random-rotations")) {
      options.random_rotations = random_rotations;
      if (!given("--rotations")) options.rotations.clear();
      if (options.rotations.empty() && random_rotations == 0)
        throw std::invalid_argument("--random-rotations 0 without --rotations leaves no captures");
    }
    if (given("--repeats")) options.repeats = repeats;
    if (given("--tilt-slant")) {
      options.lights = ParseTiltSlantList(tilt_slant);
    } else if (given("--light-vectors")) {
      options.lights = ParseLightVectors(light_vectors);
    } else if (given("--light-file")) {
      options.lights = ReadLightFile(light_file);
    } else if (!default_catalogue || given("--lights") || given("--slant")) {
      const int count = given("--lights") || !default_catalogue
                            ? num_lights
                            : static_cast<int>(options.lights.size());
      options.lights = RingLights(count, slant);
    }
    if (given("--slant") &&
        (given("--tilt-slant") || given("--light-vectors") || given("--light-file")))
      throw std::invalid_argument("--slant applies to --lights only");
    if (!default_catalogue || given("--noise")) options.render.noise_sigma = noise;
    if (noise < 0 || noise >= 1) throw std::invalid_argument("--noise must be in [0, 1)");
    options.render.full_well = full_well;
    if (!default_catalogue || given("--shadows") || given("--no-shadows"))
      options.render.cast_shadows = shadows;
    if (specular < 0) throw std::invalid_argument("--specular must be >= 0");
    options.render.specular = specular;
    options.render.specular_model = ParseSpecularModel(specular_model);
    options.render.shininess = shininess;
    options.render.roughness = roughness;
    if (!(albedo_scale > 0)) throw std::invalid_argument("--albedo-scale must be > 0");
    options.render.albedo_scale = albedo_scale;
    if (given("--random-intensities")) options.random_intensities = random_intensities;
    options.surface.supersampling = supersampling;
    options.surface.psf_sigma = psf;
    if (given("--periodic")) options.periodic = periodic;

    if (calibration || calibration_only) {
      WriteCalibration(out, options, calibration_size);
      if (calibration_only) return 0;
    }
    textile::ProgressReporter progress("textile-synth", 0);  // total known at the first sample
    const CatalogueSummary summary =
        GenerateCatalogue(out, options, [&](int i, int total, const CatalogueEntry& e) {
          progress.set_total(total);
          progress.Add();
          if (!quiet) progress.MaybePrint();
          if (!quiet)
            std::printf(
                "[%*d/%d] %-22s rotation %6.1f deg  shadowed %5.1f%%  saturated %5.2f%%  %.2f s\n",
                static_cast<int>(std::to_string(total).size()), i + 1, total, e.id.c_str(),
                e.rotation_deg, 100 * e.shadowed_fraction, 100 * e.saturated_fraction, e.seconds);
          if (e.saturated_fraction > options.warn_saturated)
            std::fprintf(
                stderr,
                "textile-synth: warning: %s: %.2f%% of pixels saturate; lower --albedo-scale "
                "or --specular\n",
                e.id.c_str(), 100 * e.saturated_fraction);
          std::fflush(stdout);
        });
    if (!quiet && progress.total() > 1) progress.PrintNow();
    const size_t n = summary.entries.size();
    std::printf(
        "textile-synth: wrote %zu sample%s (%d class%s, %dx%d, %zu light%s) to %s in %.2f s\n", n,
        n == 1 ? "" : "s", summary.classes, summary.classes == 1 ? "" : "es", options.width,
        options.height, options.lights.size(), options.lights.size() == 1 ? "" : "s", out.c_str(),
        summary.seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textile-synth: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
