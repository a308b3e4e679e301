#include "indexer/synth/weave_pattern.h"

#include <stdexcept>
#include <utility>
#include <vector>

namespace textile::synth {
namespace {

int Mod(int a, int n) { return ((a % n) + n) % n; }

// Builds a repeat from a predicate over (end, pick).
template <typename Fn>
WeavePattern FromPredicate(int ends, int picks, Fn warp_on_top) {
  std::vector<unsigned char> cells(static_cast<size_t>(ends) * picks);
  for (int pick = 0; pick < picks; ++pick)
    for (int end = 0; end < ends; ++end) cells[pick * ends + end] = warp_on_top(end, pick) ? 1 : 0;
  return WeavePattern(ends, picks, std::move(cells));
}

// A regular a/b twill: the warp floats over `up` picks and under `down`, moving one end per pick.
WeavePattern Twill(int up, int down) {
  const int n = up + down;
  return FromPredicate(n, n, [=](int end, int pick) { return Mod(end + pick, n) < up; });
}

// An n x n block version of plain weave (basket / hopsack).
WeavePattern Basket(int block) {
  const int n = 2 * block;
  return FromPredicate(n, n,
                       [=](int end, int pick) { return (end / block + pick / block) % 2 == 0; });
}

}  // namespace

WeavePattern::WeavePattern(int ends, int picks, std::vector<unsigned char> warp_on_top)
    : ends_(ends), picks_(picks), warp_on_top_(std::move(warp_on_top)) {
  if (ends_ <= 0 || picks_ <= 0 || warp_on_top_.size() != static_cast<size_t>(ends_) * picks_)
    throw std::invalid_argument("weave pattern: matrix size does not match ends x picks");
}

bool WeavePattern::WarpOnTop(int end, int pick) const {
  return warp_on_top_[Mod(pick, picks_) * ends_ + Mod(end, ends_)] != 0;
}

WeavePattern MakeWeavePattern(Weave weave) {
  switch (weave) {
    case Weave::kPlain:
      return Twill(1, 1);
    case Weave::kTwill21:
      return Twill(2, 1);
    case Weave::kTwill22:
      return Twill(2, 2);
    case Weave::kTwill31:
      return Twill(3, 1);
    case Weave::kSatin5:
      // Warp-faced 5-end satin, move 2: one weft interlacing per end and per pick, never adjacent.
      return FromPredicate(5, 5, [](int end, int pick) { return end != Mod(2 * pick, 5); });
    case Weave::kBasket2:
      return Basket(2);
    case Weave::kHopsack3:
      return Basket(3);
    case Weave::kRibWarp:
      return FromPredicate(2, 4, [](int end, int pick) { return (end + pick / 2) % 2 == 0; });
    case Weave::kRibWeft:
      return FromPredicate(4, 2, [](int end, int pick) { return (end / 2 + pick) % 2 == 0; });
    case Weave::kHerringbone:
      // 2/2 twill whose diagonal reverses every 4 ends; the mirrored half is shifted so that the
      // floats meet point to point at the reversal line.
      return FromPredicate(8, 4, [](int end, int pick) {
        const int e = end < 4 ? end : 7 - end;
        return Mod(e + pick, 4) < 2;
      });
    case Weave::kHoundstooth:
      return Twill(2, 2);
  }
  throw std::invalid_argument("unknown weave");
}

Weave ParseWeave(const std::string& name) { return kWeaveNames.Parse(name); }

std::string ToString(Weave weave) { return std::string(kWeaveNames.Name(weave)); }

const std::vector<Weave>& AllWeaves() {
  static constexpr auto kValues = kWeaveNames.Values();
  static const std::vector<Weave> all(kValues.begin(), kValues.end());
  return all;
}

}  // namespace textile::synth
