#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "indexer/core/enum_names.h"

namespace textile::features {

// The three data types (thesis §7.4; docs/design.md, "Texture features"): albedo (R, G, B), normal
// (3 channels) and gradient (g = |(p, q)|, 1 channel).
enum class DataType { kAlbedo, kNormal, kGradient };

// The ten methods (docs/design.md, "Texture features"; thesis §7.6.2-7.6.11), then the local
// binary patterns (LBP riu2, Ojala et al. 2002; completed LBP, Guo et al. 2010), in registry order
// (method_registry.h).
enum class Method {
  kHistogram,
  kRing,
  kWedge,
  kGabor,
  kSchmid,
  kLeungMalik,
  kMr8,
  kMr4,
  kPolarogram,
  kCombined,
  kLbp,
  kClbp,
};

// The data types' names, "albedo", "normal", "gradient" (JSON "data", the store's keys, the
// --data flag); every parser and printer of a data type reads this table.
inline constexpr auto kDataTypeNames = MakeEnumNames<DataType>(
    "data type",
    {{DataType::kAlbedo, "albedo"}, {DataType::kNormal, "normal"}, {DataType::kGradient, "gradient"}});
inline constexpr std::array<DataType, kDataTypeNames.size()> kAllDataTypes = kDataTypeNames.Values();

inline std::string ToString(DataType data) { return std::string(kDataTypeNames.Name(data)); }
inline DataType ParseDataType(std::string_view text) { return kDataTypeNames.Parse(text); }

// The methods' names and everything else about them live in their registry (method_registry.h:
// kMethodNames, kAllMethods). Parse throws std::invalid_argument listing the known names.
std::string ToString(Method method);
Method ParseMethod(std::string_view text);

int NumChannels(DataType data);

// An orientation axis inside a part of a vector (thesis §7.7). The part is laid out as
// blocks of length * stride values; element (block b, bin k, lane j) sits at
//   offset + b * length * stride + k * stride + j.
// A shift by m bins maps bin k to (k + m) mod length in every block at once.
// Bin k + 1 is bin k turned counter-clockwise (x right, y up) by degrees_per_bin; bin 0 is the
// method's reference direction (wedge, Gabor, polarogram: frequency angle 0, the +u axis;
// Leung-Malik: its unrotated filters, whose frequency lobes lie on the v axis).
struct OrientationAxis {
  int length = 0;
  int stride = 1;
  double degrees_per_bin = 0;

  double period_deg() const { return length * degrees_per_bin; }
  bool operator==(const OrientationAxis&) const = default;
};

// A contiguous range of a vector with its own offset rule (a method inside "combined", or the
// oriented and isotropic halves of Leung-Malik).
struct Part {
  Method method = Method::kHistogram;
  int offset = 0;
  int size = 0;
  std::optional<OrientationAxis> axis;  // nullopt: compared with the plain Euclidean distance

  bool operator==(const Part&) const = default;
};

// One feature vector of one sample, data type and method. Layouts (channel-major; channels
// R, G, B for albedo, n_l, n_t, n_z for normal (see channels.h), g for gradient):
//   histogram [512] ((b0 * 8 + b1) * 8 + b2; gradient: g bin) | ring [c][20] | wedge [c][20]
//   (axis 20 x 9 deg) | gabor [c][band 5][orient 6] (axis 6 x 30 deg) | schmid [c][13] |
//   leung_malik part 1 [c][edge|bar][scale 3][orient 6] (axis 6 x 30 deg), part 2 [c][12] |
//   mr8 [c][G, LoG, edge x3, bar x3] | mr4 [c][G, LoG, edge, bar] | polarogram [c][360]
//   (axis 360 x 1 deg) | combined: the nine above in that order, each scaled to unit norm |
//   lbp [radius (8,1) 10 | (16,2) 18 | (24,3) 26] (one grey channel: albedo luminance, n_z, g)
//   | clbp [radius][S (P+2) | M x C (P+2) x 2] (completed_lbp.h).
struct FeatureVector {
  std::string id;
  DataType data = DataType::kAlbedo;
  Method method = Method::kHistogram;
  // The compared values (float32, <= 8 KB, thesis §7.3): filter banks give the log mean energy
  // log(kLogEnergyFloor + O / N), O = sum_xy e(x, y)^2 (thesis eq. 7.6.3.5), N pixels;
  // histograms give bin fractions; "combined" holds every part scaled to unit L2 norm; lbp and
  // clbp hold sqrt(bin fraction) per radius (Hellinger: their L2 is chi-square-like).
  // Why log: filter energies span decades, and a rotation between orientation samples scales the
  // strongest outputs by up to ~2; in log units that is a bounded offset whatever the energy, so
  // the Euclidean distance weighs every filter alike. Measured (rotated copies vs 7 other
  // textures, 8 x 4 angles x 8 seed sets; Brodatz nearest-texture of 78): Gabor failures 3/256
  // (sqrt O/N) vs 0/256 (log), energy O/N 38-62/256; Brodatz ring 74 vs 78, polarogram 63 vs 71,
  // MR4 74 vs 76, wedge/Gabor/Schmid 77 vs 78.
  std::vector<float> values;
  // The axis when the vector is one part; nullopt for non-directional or multi-part vectors.
  std::optional<OrientationAxis> axis;
  // Always at least one part covering [0, values.size()).
  std::vector<Part> parts;
  // Unnormalised outputs in double: filter energies O = sum_xy e^2 (thesis eq. 7.6.3.5), or
  // histogram counts; "combined" concatenates its parts' raw outputs.
  std::vector<double> raw;
};

// Floor added to the mean energy O / N before the log: about the 8-bit quantisation noise that
// one filter of a bank collects, so energies below it (noise, constant images) stay finite and
// do not dominate the distance.
inline constexpr double kLogEnergyFloor = 1e-8;

// The thesis's size limit per feature vector (§7.3).
inline constexpr size_t kMaxVectorBytes = 8192;

}  // namespace textile::features
