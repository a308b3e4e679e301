#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "indexer/synth/weave_pattern.h"

namespace textile::synth {

// Everything that defines one textile (one retrieval class): weave, yarn geometry, colours and
// the seed of its per-yarn irregularities. Lengths are in pixels of the rendered image (the
// capture's sampling), heights too (docs/design.md: h in pixel units). Warp ends run along y and
// are spaced along x; weft picks run along x and are spaced along y.
struct TextileSpec {
  Weave weave = Weave::kPlain;
  double warp_spacing = 8.0;  // distance between neighbouring ends (px)
  double weft_spacing = 8.0;  // distance between neighbouring picks (px)
  double warp_width = 0.85;   // yarn width as a fraction of its spacing (< 1 leaves gaps)
  double weft_width = 0.85;
  double thickness = 0.18;        // yarn tube height as a fraction of the mean spacing
  double crimp = 0.35;            // over/under undulation amplitude as a fraction of the thickness
  double profile_exponent = 1.5;  // cross-section cos(pi a / 2)^e, |a| <= 1; e > 1 meets the
                                  // floor with zero slope, so heights stay C1
  double twist_amplitude = 0.06;  // fibre-twist ripple height as a fraction of the thickness
  int twists_per_crossing = 2;    // ripples per spacing along the yarn (integer: keeps tiling)
  double twist_angle_deg = 30.0;  // ripple inclination to the yarn axis (Z twist; < 0 for S)
  double jitter = 0.04;           // per-yarn centre / width / thickness spread, fraction
  int jitter_cycle = 0;           // yarns after which the irregularities repeat; 0: automatic
                                  // (the weave and colour repeat, stretched to >= 8 yarns)
  double albedo_noise = 0.04;     // fibre streaks and dye variation, relative
  // Colour sequences (linear RGB in [0, 1]), one entry per yarn, repeating: {A} is solid,
  // {A,A,A,B} a stripe, equal warp and weft sequences a check.
  std::vector<cv::Vec3f> warp_colours = {cv::Vec3f(0.6f, 0.6f, 0.6f)};
  std::vector<cv::Vec3f> weft_colours = {cv::Vec3f(0.5f, 0.5f, 0.5f)};
  std::uint64_t seed = 1;

  // Yarns per irregularity cycle (jitter_cycle resolved) for warp and weft.
  int WarpCycle() const;
  int WeftCycle() const;
  // The repeat of the whole textile in pixels along x and y at rotation 0: a tile whose size is
  // a multiple of it (and whose spacings are integers) is exactly periodic.
  cv::Size2d RepeatPixels() const;
  // Throws std::invalid_argument on unusable values (non-positive spacing, width outside (0,1]...).
  void Validate() const;
};

// A plausible random textile of the given weave: spacing, yarn shape and a colour scheme (solid,
// warp stripes, weft stripes or a check; 4-and-4 check for houndstooth) drawn from `seed`.
// Spacings are integers from 8 to 12 px (ribs: +2 for the thick yarn), so tiles can be made
// periodic and central differences resolve the yarns.
// `main_colour` >= 0 picks the first colour from the palette (taken modulo its size) instead of
// at random, so a catalogue can give every class a different dominant colour.
TextileSpec RandomTextileSpec(Weave weave, std::uint64_t seed, int main_colour = -1);

// The same textile with its yarn spacings stretched (or shrunk, whichever is nearer) so that a
// width x height tile holds a whole number of repeats: GenerateSurface at rotation 0 is then
// exactly periodic (what FFT integration such as Frankot-Chellappa assumes).
TextileSpec FitToTile(const TextileSpec& spec, int width, int height);

nlohmann::json ToJson(const TextileSpec& spec);

// Mixes integers into a well-spread 64-bit value (splitmix64 finaliser, Steele et al. 2014);
// used to derive independent, reproducible seeds and per-yarn random values.
std::uint64_t HashCombine(std::uint64_t a, std::uint64_t b);
// A value in [0, 1) determined by (seed, a, b).
double HashUniform(std::uint64_t seed, std::int64_t a, std::int64_t b);

}  // namespace textile::synth
