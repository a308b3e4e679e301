#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "indexer/core/photometric_sample.h"
#include "indexer/synth/capture_renderer.h"
#include "indexer/synth/heightfield.h"
#include "indexer/synth/lights.h"
#include "indexer/synth/textile_spec.h"

namespace textile::eval {

// Conditions of one synthetic photometric capture (textile::synth's renderer), including the
// ways a capture goes wrong that the stability sweeps vary: sensor noise, shadows and highlights
// (RenderOptions), defocus, a textile seen at another scale, and light directions or intensities
// that differ from what the solver is told (miscalibration).
struct CaptureConditions {
  int size = 128;  // square captures
  std::vector<synth::Light> lights = synth::RingLights(4, 45);
  synth::RenderOptions render = [] {
    synth::RenderOptions r;
    r.noise_sigma = 0.002;
    return r;
  }();
  synth::SurfaceOptions surface;
  double blur_sigma_px = 0;  // Gaussian blur of every captured image (0: none)
  double scale = 1;          // yarn spacings x scale: the textile seen larger (> 1) or smaller
  double relief = 1;         // yarn thickness x relief: deeper (> 1) or flatter relief
  // Miscalibration: each light direction the solver is told is turned by this angle about a
  // random axis perpendicular to it; each intensity it is told is off by +- this fraction
  // (random sign per light and channel).
  double direction_error_deg = 0;
  double intensity_error = 0;
};

struct SyntheticCapture {
  synth::GroundTruth truth;
  PhotometricSample sample;  // what a reader of the written DiLiGenT directory would get
  synth::RenderStats stats;
};

// Renders `spec` rotated by rotation_deg under `conditions`; the images are quantised to 16 bits
// as textile-synth writes them (io::QuantiseToPng16), so the sample equals reading the written
// capture back. Deterministic for a given seed (noise and miscalibration draws).
SyntheticCapture Capture(const synth::TextileSpec& spec, double rotation_deg,
                         const CaptureConditions& conditions, uint64_t seed, const std::string& id);

// The textile of class `index` for an evaluation seed (the synth catalogue's own derivation:
// weave cycled over `weaves`, colours and yarns from the seed), fitted to a size x size tile
// when `periodic`.
synth::TextileSpec EvalTextile(uint64_t seed, int index, const std::vector<synth::Weave>& weaves,
                               int size, bool periodic);
std::string EvalClassName(const std::vector<synth::Weave>& weaves, int index);

}  // namespace textile::eval
