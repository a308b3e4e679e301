#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/surface.h"
#include "indexer/features/feature_vector.h"

namespace textile::features {

// Rotation-invariant uniform local binary patterns, LBP^riu2_{P,R} (Ojala, Pietikainen, Maenpaa,
// IEEE PAMI 24(7), 2002, eq. 9-10), and the circular sampling the LBP family shares.
//
// Sampling: P neighbours on a circle of radius R, neighbour p at (row, col) offset
// (-R sin(2 pi p / P), R cos(2 pi p / P)) rounded to 5 decimals and bilinearly interpolated, as
// scikit-image's local_binary_pattern does. Only the first quarter's neighbours are computed;
// the others are those turned by exact multiples of 90 deg (same weights, pixel offsets turned),
// so an image turned by 90 deg yields bit-identical neighbour values and codes (P % 4 == 0).
// The difference g_p - g_c is interpolated as sum_k w_k (I_k - g_c): a flat neighbourhood gives
// exactly 0, where interpolating I first would give g_c (1 +- eps) and a random sign.
// Sign: s(d) = d >= -tau, tau = 1e-12 max |I| (far below any difference of quantised data, far
// above double rounding).
//
// Pixels counted: centres whose whole (2 ceil(R) + 1)^2 box lies inside the image and is valid
// (inside the mask, finite); a radius with no such centre gives an empty histogram.
//
// Where each data type is rotation invariant as a grey image (one channel each):
//  - albedo: the luminance Y = 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601): the patterns of
//    texture, not colour (colour is the histogram's); one channel keeps the vectors small;
//  - normal: n_z only (n_x, n_y turn with the sample; n_z is the slope's cosine, a scalar);
//  - gradient: g = |(p, q)|, a scalar.

struct LbpRadius {
  int points = 8;
  double radius = 1;
};
// The three (P, R) of Ojala et al. 2002 and Guo et al. 2010.
inline constexpr std::array<LbpRadius, 3> kLbpRadii = {{{8, 1.0}, {16, 2.0}, {24, 3.0}}};

// riu2 codes of P neighbours: 0..P (uniform patterns by their number of ones), P + 1 (others).
constexpr int Riu2Bins(int points) { return points + 2; }
inline constexpr int kLbpBins = Riu2Bins(8) + Riu2Bins(16) + Riu2Bins(24);  // 54

// Ones of a 32-bit word, inline (the builds target no particular CPU, and without a popcount
// instruction __builtin_popcount is a library call).
constexpr int Ones(uint32_t v) {
  v = v - ((v >> 1) & 0x55555555u);
  v = (v & 0x33333333u) + ((v >> 2) & 0x33333333u);
  return int((((v + (v >> 4)) & 0x0f0f0f0fu) * 0x01010101u) >> 24);
}

// riu2 code of a P-bit pattern (bit p = s(g_p - g_c)): the number of ones when the circular
// number of 0/1 transitions U is at most 2, else P + 1.
constexpr int Riu2Code(uint32_t bits, int points) {
  const uint32_t mask = points == 32 ? ~0u : (1u << points) - 1u;
  bits &= mask;
  const uint32_t rotated = ((bits >> 1) | (bits << (points - 1))) & mask;
  return Ones(bits ^ rotated) <= 2 ? Ones(bits) : points + 1;
}
static_assert(Riu2Code(0b00000000u, 8) == 0 && Riu2Code(0b11111111u, 8) == 8 &&
              Riu2Code(0b00111000u, 8) == 3 && Riu2Code(0b10000001u, 8) == 2 &&
              Riu2Code(0b01010000u, 8) == 9 && Riu2Code(0xffffffu, 24) == 24);

// One data type as the grey image the LBP family reads (CV_64F) and which of its pixels are
// centres at each radius (CV_8U, 255 = counted), in kLbpRadii order. Throws SampleError naming
// the sample when the map is missing, not float, or has no valid pixel.
struct PatternImage {
  cv::Mat grey;
  std::array<cv::Mat, kLbpRadii.size()> centres;
  double tau = 0;  // the sign's tolerance
};
PatternImage MakePatternImage(const Surface& surface, DataType data);

// The neighbour differences d_p = g_p - g_c of one radius, one image row and one neighbour at a
// time (the rows read stay in cache while every neighbour of a row is computed). Throws
// std::invalid_argument unless P is a multiple of 4 in [4, 32] and R > 0.
class CircularNeighbours {
 public:
  explicit CircularNeighbours(LbpRadius radius);
  int points() const { return points_; }
  int border() const { return border_; }  // ceil(R): the interior box's margin
  // d[x] = d_p at (y, x) for x in [border, cols - border); y in [border, rows - border).
  void RowDifferences(const cv::Mat& grey, int y, int p, double* d) const;

 private:
  struct Tap {
    int dy = 0, dx = 0;
    double w = 0;
  };
  int points_ = 0, border_ = 0;
  std::vector<std::array<Tap, 4>> taps_;  // per neighbour
};

// Counts of the riu2 codes per radius, concatenated (kLbpBins values).
std::vector<double> LbpCounts(const Surface& surface, DataType data);

}  // namespace textile::features
