#include "indexer/synth/textile_spec.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace textile::synth {
namespace {

// A small palette of dyed-yarn colours (linear RGB), dark to light, so random schemes look like
// cloth rather than noise.
const std::vector<cv::Vec3f>& Palette() {
  static const std::vector<cv::Vec3f> palette = {
      {0.05f, 0.06f, 0.18f},  // navy
      {0.35f, 0.03f, 0.04f},  // burgundy
      {0.08f, 0.22f, 0.08f},  // bottle green
      {0.55f, 0.42f, 0.25f},  // camel
      {0.70f, 0.66f, 0.58f},  // ecru
      {0.15f, 0.15f, 0.16f},  // charcoal
      {0.62f, 0.20f, 0.05f},  // rust
      {0.20f, 0.35f, 0.60f},  // denim blue
      {0.75f, 0.70f, 0.20f},  // mustard
      {0.80f, 0.80f, 0.80f},  // off-white
      {0.45f, 0.12f, 0.40f},  // plum
      {0.30f, 0.50f, 0.45f},  // sage
  };
  return palette;
}

int AutoCycle(int weave_repeat, size_t colour_repeat) {
  const int base = std::lcm(weave_repeat, static_cast<int>(std::max<size_t>(1, colour_repeat)));
  return base * ((8 + base - 1) / base);
}

}  // namespace

std::uint64_t HashCombine(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a + 0x9e3779b97f4a7c15ULL + (b << 6) + (b >> 2) + b * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double HashUniform(std::uint64_t seed, std::int64_t a, std::int64_t b) {
  const std::uint64_t h =
      HashCombine(HashCombine(seed, static_cast<std::uint64_t>(a)), static_cast<std::uint64_t>(b));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);  // 53 bits
}

int TextileSpec::WarpCycle() const {
  if (jitter_cycle > 0) return jitter_cycle;
  return AutoCycle(MakeWeavePattern(weave).ends(), warp_colours.size());
}

int TextileSpec::WeftCycle() const {
  if (jitter_cycle > 0) return jitter_cycle;
  return AutoCycle(MakeWeavePattern(weave).picks(), weft_colours.size());
}

cv::Size2d TextileSpec::RepeatPixels() const {
  const WeavePattern pattern = MakeWeavePattern(weave);
  const int ends =
      std::lcm(std::lcm(pattern.ends(), static_cast<int>(warp_colours.size())), WarpCycle());
  const int picks =
      std::lcm(std::lcm(pattern.picks(), static_cast<int>(weft_colours.size())), WeftCycle());
  return {ends * warp_spacing, picks * weft_spacing};
}

void TextileSpec::Validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("textile spec: " + what);
  };
  require(warp_spacing >= 2 && weft_spacing >= 2, "yarn spacing must be at least 2 px");
  require(warp_width > 0 && warp_width <= 1 && weft_width > 0 && weft_width <= 1,
          "yarn width must be in (0, 1] of the spacing");
  require(thickness > 0, "thickness must be positive");
  require(crimp >= 0 && twist_amplitude >= 0 && jitter >= 0 && jitter < 0.25 && albedo_noise >= 0,
          "crimp, twist, albedo noise must be >= 0 and jitter in [0, 0.25)");
  require(profile_exponent > 0, "profile exponent must be positive");
  require(twists_per_crossing >= 0 && jitter_cycle >= 0, "counts must be >= 0");
  require(!warp_colours.empty() && !weft_colours.empty(), "colour sequences must not be empty");
}

TextileSpec RandomTextileSpec(Weave weave, std::uint64_t seed, int main_colour) {
  cv::RNG rng(HashCombine(seed, 0x7e711e));
  TextileSpec spec;
  spec.weave = weave;
  spec.seed = seed;
  spec.warp_spacing = rng.uniform(8, 13);
  spec.weft_spacing = rng.uniform(0.0, 1.0) < 0.6 ? spec.warp_spacing : rng.uniform(8, 13);
  if (weave == Weave::kRibWarp) spec.weft_spacing = spec.warp_spacing + 2;  // ribs: thicker picks
  if (weave == Weave::kRibWeft) spec.warp_spacing = spec.weft_spacing + 2;
  spec.warp_width = rng.uniform(0.78, 0.95);
  spec.weft_width = rng.uniform(0.78, 0.95);
  spec.thickness = rng.uniform(0.14, 0.24);
  spec.crimp = rng.uniform(0.25, 0.45);
  spec.profile_exponent = rng.uniform(1.2, 2.0);
  spec.twist_amplitude = rng.uniform(0.03, 0.08);
  spec.twists_per_crossing = rng.uniform(1, 4);
  spec.twist_angle_deg = (rng.uniform(0, 2) == 0 ? -1 : 1) * rng.uniform(20.0, 40.0);
  spec.jitter = rng.uniform(0.02, 0.06);

  const auto& palette = Palette();
  const int n = static_cast<int>(palette.size());
  const int drawn = rng.uniform(0, n);  // drawn either way, so other draws do not shift
  const int a = main_colour >= 0 ? main_colour % n : drawn;
  const int b = (a + rng.uniform(1, n)) % n;  // different from a
  const cv::Vec3f ca = palette[a], cb = palette[b];
  if (weave == Weave::kHoundstooth) {
    spec.warp_colours = {ca, ca, ca, ca, cb, cb, cb, cb};
    spec.weft_colours = spec.warp_colours;
    return spec;
  }
  switch (rng.uniform(0, 4)) {
    case 0:  // solid, weft a shade apart (as in chambray)
      spec.warp_colours = {ca};
      spec.weft_colours = {cb};
      break;
    case 1: {  // warp stripes
      const int wide = rng.uniform(3, 7);
      spec.warp_colours.assign(wide, ca);
      spec.warp_colours.insert(spec.warp_colours.end(), rng.uniform(1, 3), cb);
      spec.weft_colours = {ca};
      break;
    }
    case 2: {  // weft stripes
      spec.weft_colours.assign(rng.uniform(3, 7), cb);
      spec.weft_colours.insert(spec.weft_colours.end(), rng.uniform(1, 3), ca);
      spec.warp_colours = {cb};
      break;
    }
    default: {  // check: the same sequence in both directions (gingham / tartan-like)
      const int k = rng.uniform(2, 5);
      spec.warp_colours.assign(k, ca);
      spec.warp_colours.insert(spec.warp_colours.end(), k, cb);
      spec.weft_colours = spec.warp_colours;
      break;
    }
  }
  return spec;
}

TextileSpec FitToTile(const TextileSpec& spec, int width, int height) {
  // Yarns across the tile: the multiple of the weave-and-colour repeat nearest to the present
  // count; the irregularities then cycle with the gcd of both counts so they repeat too.
  const WeavePattern pattern = MakeWeavePattern(spec.weave);
  const int base_x = std::lcm(pattern.ends(), static_cast<int>(spec.warp_colours.size()));
  const int base_y = std::lcm(pattern.picks(), static_cast<int>(spec.weft_colours.size()));
  auto yarns = [](double size, double spacing, int base) {
    return base * std::max(1, static_cast<int>(std::lround(size / spacing / base)));
  };
  const int nx = yarns(width, spec.warp_spacing, base_x);
  const int ny = yarns(height, spec.weft_spacing, base_y);
  TextileSpec out = spec;
  out.warp_spacing = static_cast<double>(width) / nx;
  out.weft_spacing = static_cast<double>(height) / ny;
  out.jitter_cycle = std::gcd(nx, ny);
  out.Validate();
  return out;
}

nlohmann::json ToJson(const TextileSpec& spec) {
  auto colours = [](const std::vector<cv::Vec3f>& seq) {
    nlohmann::json out = nlohmann::json::array();
    for (const cv::Vec3f& c : seq) out.push_back({c[0], c[1], c[2]});
    return out;
  };
  return {
      {"weave", ToString(spec.weave)},
      {"warp_spacing", spec.warp_spacing},
      {"weft_spacing", spec.weft_spacing},
      {"warp_width", spec.warp_width},
      {"weft_width", spec.weft_width},
      {"thickness", spec.thickness},
      {"crimp", spec.crimp},
      {"profile_exponent", spec.profile_exponent},
      {"twist_amplitude", spec.twist_amplitude},
      {"twists_per_crossing", spec.twists_per_crossing},
      {"twist_angle_deg", spec.twist_angle_deg},
      {"jitter", spec.jitter},
      {"jitter_cycle", spec.jitter_cycle},
      {"albedo_noise", spec.albedo_noise},
      {"warp_colours", colours(spec.warp_colours)},
      {"weft_colours", colours(spec.weft_colours)},
      {"seed", spec.seed},
  };
}

}  // namespace textile::synth
