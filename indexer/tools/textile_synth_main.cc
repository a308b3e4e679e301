// textile-synth: writes a synthetic catalogue of woven textiles captured by photometric stereo
// (DiLiGenT-format sample directories with ground truth, plus manifest.jsonl). See --help.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>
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

// The command line: flag values as given, before they are laid over the catalogue's options.
struct SynthOptions {
  std::string out, size = "256", weaves, rotations, tilt_slant, light_vectors, light_file;
  std::string specular_model = "blinn-phong";
  std::uint64_t seed = 1;
  int classes = 0, random_rotations = 0, repeats = 1, num_lights = 3, supersampling = 2;
  double slant = 45, noise = 0, full_well = 0, specular = 0, shininess = 40, roughness = 0.3;
  double albedo_scale = 1, psf = 0.7;
  bool shadows = true, random_intensities = false, default_catalogue = false, quiet = false;
  bool periodic = false, calibration = false, calibration_only = false;
  int calibration_size = 512;
  std::set<std::string> given;  // the long flags on the command line, "--size" etc.

  bool Given(const char* flag) const { return given.count(flag) > 0; }

  // Empty when the flags can run; otherwise what is wrong, naming the flag. Lists and names
  // (--size, --weaves, --rotations, the lights, --specular-model) are checked as they are parsed.
  std::string Check() const {
    if (Given("--random-rotations") && !Given("--rotations") && random_rotations == 0)
      return "--random-rotations 0 without --rotations leaves no captures";
    if (Given("--slant") &&
        (Given("--tilt-slant") || Given("--light-vectors") || Given("--light-file")))
      return "--slant applies to --lights only";
    if (noise < 0 || noise >= 1) return "--noise must be in [0, 1)";
    if (specular < 0) return "--specular must be >= 0";
    if (!(albedo_scale > 0)) return "--albedo-scale must be > 0";
    return "";
  }
};

// The long names of the options on the command line, as "--name"; both names of a negatable
// flag (--shadows, --no-shadows) when either is given.
std::set<std::string> GivenFlags(const CLI::App& app) {
  std::set<std::string> given;
  for (const CLI::Option* option : app.get_options())
    if (option->count() > 0)
      for (const std::string& name : option->get_lnames()) given.insert("--" + name);
  return given;
}

// Flags are added in the order --help lists them.
void AddSampleFlags(CLI::App& app, SynthOptions* o) {
  app.add_option("--out", o->out, "Output catalogue directory (created)")
      ->required()
      ->type_name("DIR");
  app.add_option("--seed", o->seed, "Random seed: textiles, random rotations, noise (default 1)")
      ->type_name("N");
  app.add_option("--size", o->size, "Image size N (square) or WxH, at least 8 (default 256)")
      ->type_name("N|WxH");
  app.add_option(
         "--weaves", o->weaves,
         "Comma-separated weaves, cycled over the classes (default: all): " + kWeaveNames.Joined())
      ->type_name("LIST");
  app.add_option("--classes", o->classes, "Number of distinct textiles (default: one per weave)")
      ->type_name("N")
      ->check(CLI::PositiveNumber);
  app.add_option("--rotations", o->rotations,
                 "Comma-separated rotations in degrees, counter-clockwise, "
                 "one capture each per textile (default 0)")
      ->type_name("LIST");
  app.add_option("--random-rotations", o->random_rotations,
                 "Add K captures per textile at uniform random rotations")
      ->type_name("K")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--repeats", o->repeats, "Noise realisations per rotation (default 1)")
      ->type_name("R")
      ->check(CLI::PositiveNumber);
}

void AddLightFlags(CLI::App& app, SynthOptions* o) {
  auto* lights_opt = app.add_option("--lights", o->num_lights,
                                    "N lights evenly spaced in tilt at --slant (default 3)")
                         ->type_name("N")
                         ->check(CLI::PositiveNumber);
  auto* ts_opt = app.add_option("--tilt-slant", o->tilt_slant,
                                "Explicit lights as tilt,slant pairs in degrees: "
                                "\"t,s;t,s;...\"")
                     ->type_name("LIST");
  auto* vec_opt = app.add_option("--light-vectors", o->light_vectors,
                                 "Explicit light vectors \"x,y,z;x,y,z;...\" "
                                 "(normalised; z > 0)")
                      ->type_name("LIST");
  auto* file_opt = app.add_option("--light-file", o->light_file,
                                  "DiLiGenT light_directions.txt (intensities from a "
                                  "light_intensities.txt beside it)")
                       ->type_name("PATH");
  lights_opt->excludes(ts_opt)->excludes(vec_opt)->excludes(file_opt);
  ts_opt->excludes(vec_opt)->excludes(file_opt);
  vec_opt->excludes(file_opt);
  app.add_option("--slant", o->slant,
                 "Slant of the --lights ring in degrees, in (0, 90) (default 45)")
      ->type_name("DEG");
}

void AddRenderFlags(CLI::App& app, SynthOptions* o) {
  app.add_option("--noise", o->noise,
                 "Gaussian sensor noise sigma, fraction of full scale (default 0)")
      ->type_name("SIGMA");
  app.add_option("--shot-noise", o->full_well,
                 "Add shot noise for this full-well capacity in electrons (default 0: off)")
      ->type_name("E")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--shadows,!--no-shadows", o->shadows, "Cast shadows on or off (default on)");
  app.add_option("--specular", o->specular,
                 "Specular coefficient k_s (default 0: Lambertian only)")
      ->type_name("K_S");
  app.add_option("--specular-model", o->specular_model,
                 kSpecularModelNames.Joined(" or ") + " (default blinn-phong)")
      ->type_name("NAME");
  app.add_option("--shininess", o->shininess, "Blinn-Phong exponent (default 40)")
      ->type_name("X");
  app.add_option("--roughness", o->roughness, "Torrance-Sparrow Beckmann roughness (default 0.3)")
      ->type_name("M");
  app.add_option("--albedo-scale", o->albedo_scale,
                 "Multiply albedo by S so that images do not saturate (default 1)")
      ->type_name("S");
  app.add_flag("--random-intensities", o->random_intensities,
               "Random per-light RGB intensities in [0.8, 1.2] (written to light_intensities.txt)");
  app.add_option("--supersampling", o->supersampling,
                 "Sub-samples per pixel and axis (default 2)")
      ->type_name("N")
      ->check(CLI::Range(1, 8));
  app.add_option(
         "--psf", o->psf,
         "Camera PSF sigma in pixels, applied to all ground-truth maps (default 0.7; 0: off)")
      ->type_name("SIGMA")
      ->check(CLI::Range(0.0, 4.0));
}

void AddRunFlags(CLI::App& app, SynthOptions* o) {
  app.add_flag(
      "--periodic", o->periodic,
      "Fit yarn spacings to the tile so that rotation-0 captures repeat exactly (FFT tests)");
  app.add_flag(
      "--default-catalogue", o->default_catalogue,
      "The embedded default catalogue: 6 textiles x rotations 0, 30 and one random = 18 samples, "
      "128x128, 4 lights at slant 50, noise 0.002, shadows on; options given explicitly override "
      "it");
  app.add_flag("--calibration", o->calibration,
               "Also render the rig's calibration captures under the same lights: "
               "OUT/calibration/chrome and OUT/calibration/matte (mirror and matte spheres, "
               "off-centre by the seed, with --noise), the true light_directions.txt, "
               "light_intensities.txt and scene.json beside them (textile-calibrate reads them)");
  app.add_flag("--calibration-only", o->calibration_only,
               "Render the calibration captures only, no catalogue");
  app.add_option("--calibration-size", o->calibration_size,
                 "Calibration image size N (square, default 512)")
      ->type_name("N")
      ->check(CLI::Range(64, 4096));
  app.add_flag("-q,--quiet", o->quiet, "No progress lines");
}

// Size, weaves, classes and the captures of each class over `options`.
void ApplySampleFlags(const SynthOptions& o, CatalogueOptions* options) {
  options->seed = o.seed;
  if (!o.default_catalogue || o.Given("--size"))
    ParseSize(o.size, &options->width, &options->height);
  if (o.Given("--weaves")) {
    options->weaves.clear();
    for (const std::string& name : textile::SplitFields(o.weaves, ','))
      options->weaves.push_back(ParseWeave(name));
    if (options->weaves.empty()) throw std::invalid_argument("--weaves: empty list");
  }
  if (o.Given("--classes")) options->classes = o.classes;
  if (o.Given("--rotations")) {
    options->rotations = ParseRotations(o.rotations);
    if (o.default_catalogue && !o.Given("--random-rotations")) options->random_rotations = 0;
  }
  if (o.Given("--random-rotations")) {
    options->random_rotations = o.random_rotations;
    if (!o.Given("--rotations")) options->rotations.clear();
  }
  if (o.Given("--repeats")) options->repeats = o.repeats;
}

// The lights: explicit ones, or a ring of --lights at --slant (the default catalogue keeps its
// own unless either is given).
void ApplyLightFlags(const SynthOptions& o, CatalogueOptions* options) {
  if (o.Given("--tilt-slant")) {
    options->lights = ParseTiltSlantList(o.tilt_slant);
  } else if (o.Given("--light-vectors")) {
    options->lights = ParseLightVectors(o.light_vectors);
  } else if (o.Given("--light-file")) {
    options->lights = ReadLightFile(o.light_file);
  } else if (!o.default_catalogue || o.Given("--lights") || o.Given("--slant")) {
    const int count = o.Given("--lights") || !o.default_catalogue
                          ? o.num_lights
                          : static_cast<int>(options->lights.size());
    options->lights = RingLights(count, o.slant);
  }
  if (o.Given("--random-intensities")) options->random_intensities = o.random_intensities;
}

void ApplyRenderFlags(const SynthOptions& o, CatalogueOptions* options) {
  if (!o.default_catalogue || o.Given("--noise")) options->render.noise_sigma = o.noise;
  options->render.full_well = o.full_well;
  if (!o.default_catalogue || o.Given("--shadows") || o.Given("--no-shadows"))
    options->render.cast_shadows = o.shadows;
  options->render.specular = o.specular;
  options->render.specular_model = ParseSpecularModel(o.specular_model);
  options->render.shininess = o.shininess;
  options->render.roughness = o.roughness;
  options->render.albedo_scale = o.albedo_scale;
  options->surface.supersampling = o.supersampling;
  options->surface.psf_sigma = o.psf;
  if (o.Given("--periodic")) options->periodic = o.periodic;
}

// The catalogue's options: the flags given over the default catalogue (--default-catalogue) or
// over the plain defaults. Throws std::invalid_argument naming a flag that does not parse.
CatalogueOptions MakeCatalogueOptions(const SynthOptions& o) {
  CatalogueOptions options = o.default_catalogue ? DefaultCatalogueOptions() : CatalogueOptions{};
  ApplySampleFlags(o, &options);
  ApplyLightFlags(o, &options);
  ApplyRenderFlags(o, &options);
  return options;
}

// Generates the catalogue into o.out with a line per sample (unless --quiet), a warning per
// sample that saturates and a closing summary line.
void WriteCatalogue(const SynthOptions& o, const CatalogueOptions& options) {
  textile::ProgressReporter progress("textile-synth", 0);  // total known at the first sample
  const CatalogueSummary summary =
      GenerateCatalogue(o.out, options, [&](int i, int total, const CatalogueEntry& e) {
        progress.set_total(total);
        progress.Add();
        if (!o.quiet) progress.MaybePrint();
        if (!o.quiet)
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
  if (!o.quiet && progress.total() > 1) progress.PrintNow();
  const size_t n = summary.entries.size();
  std::printf(
      "textile-synth: wrote %zu sample%s (%d class%s, %dx%d, %zu light%s) to %s in %.2f s\n", n,
      n == 1 ? "" : "s", summary.classes, summary.classes == 1 ? "" : "es", options.width,
      options.height, options.lights.size(), options.lights.size() == 1 ? "" : "s",
      o.out.c_str(), summary.seconds);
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
  SynthOptions o;
  AddSampleFlags(app, &o);
  AddLightFlags(app, &o);
  AddRenderFlags(app, &o);
  AddRunFlags(app, &o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  o.given = GivenFlags(app);
  if (const std::string bad = o.Check(); !bad.empty()) {
    std::fprintf(stderr, "textile-synth: error: %s\n", bad.c_str());
    return 2;
  }
  try {
    const CatalogueOptions options = MakeCatalogueOptions(o);
    if (o.calibration || o.calibration_only) {
      WriteCalibration(o.out, options, o.calibration_size);
      if (o.calibration_only) return 0;
    }
    WriteCatalogue(o, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textile-synth: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
