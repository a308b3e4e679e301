#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "indexer/synth/capture_renderer.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"
#include "indexer/synth/weave_pattern.h"

namespace textile::synth {

// A synthetic catalogue: `classes` textiles (one class = one TextileSpec: weave, colours, yarn
// parameters), each captured at several physical rotations (and optionally several noise
// realisations per rotation); the captures of one textile are its relevant set for retrieval.
struct CatalogueOptions {
  std::uint64_t seed = 1;
  int width = 256;
  int height = 256;
  std::vector<Weave> weaves;            // cycled over the classes; empty: every weave
  int classes = 0;                      // 0: one class per weave
  std::vector<double> rotations = {0};  // degrees, counter-clockwise, for every class
  int random_rotations = 0;             // plus this many uniform in [0, 360) per class
  int repeats = 1;                      // noise realisations per rotation
  bool periodic = false;                // FitToTile every textile: rotation-0 tiles repeat exactly
  std::vector<Light> lights = RingLights(3, 45);
  bool random_intensities = false;  // per sample, uniform in [0.8, 1.2] per channel
  RenderOptions render;
  SurfaceOptions surface;
  double warn_saturated = 0.001;  // warn when more of a sample's pixels clip
};

// The small catalogue embedded as textile's default: 6 textiles of different weaves and colours
// x 3 rotations (0, 30 deg, one random) = 18 samples of 128 x 128, 4 lights at slant 50 deg,
// noise 0.002, cast shadows on, yarn spacings fitted so the rotation-0 captures tile exactly.
CatalogueOptions DefaultCatalogueOptions();

struct CatalogueEntry {
  std::string id;
  std::string path;  // relative to the catalogue directory
  std::string class_name;
  double rotation_deg = 0;
  double saturated_fraction = 0;  // worst image of the sample
  double shadowed_fraction = 0;   // mean over its images
  double seconds = 0;
};

struct CatalogueSummary {
  std::vector<CatalogueEntry> entries;
  int classes = 0;
  double seconds = 0;
};

// Progress callback: (index from 0, total, entry just written).
using CatalogueProgress = std::function<void(int, int, const CatalogueEntry&)>;

// The textile of class `index` under `options` (weave cycled, parameters from the seed; fitted
// to the tile when options.periodic).
TextileSpec CatalogueClassSpec(const CatalogueOptions& options, int index);
// "c00_plain" for class 0 of weave plain.
std::string CatalogueClassName(const CatalogueOptions& options, int index);

// Generates every sample into `dir`/CLASS/rNN (DiLiGenT directories, WriteSample) and writes
// `dir`/manifest.jsonl, one {"id", "path", "class"} per line, paths relative to `dir`.
// The same options give the same bytes. Throws std::invalid_argument on bad options.
CatalogueSummary GenerateCatalogue(const std::filesystem::path& dir,
                                   const CatalogueOptions& options,
                                   const CatalogueProgress& progress = {});

}  // namespace textile::synth
