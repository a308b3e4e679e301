#pragma once

#include <string>
#include <vector>

#include "indexer/core/enum_names.h"

namespace textile::synth {

// The weaves textile-synth knows. The weave matrix conventions follow Grosicki, "Watson's
// Textile Design and Colour" (1975): columns are warp ends (run along y), rows are weft picks
// (run along x), and a 1 marks a crossing where the warp is on top.
enum class Weave {
  kPlain,        // 1/1
  kTwill21,      // 2/1 twill
  kTwill22,      // 2/2 twill
  kTwill31,      // 3/1 twill
  kSatin5,       // 5-end warp-faced satin, move 2
  kBasket2,      // 2x2 basket (matt)
  kHopsack3,     // 3x3 hopsack
  kRibWarp,      // warp rib: each end floats over 2 picks
  kRibWeft,      // weft rib: each pick floats over 2 ends
  kHerringbone,  // 2/2 twill reversed every 4 ends
  kHoundstooth,  // 2/2 twill; the classic check comes from 4-and-4 colour sequences
};

// A weave repeat: rows() picks by cols() ends; WarpOnTop(end, pick) wraps both indices.
class WeavePattern {
 public:
  WeavePattern(int ends, int picks, std::vector<unsigned char> warp_on_top);

  int ends() const { return ends_; }    // columns: warp yarns per repeat
  int picks() const { return picks_; }  // rows: weft yarns per repeat
  // Any integers, negative too: the pattern repeats in both directions.
  bool WarpOnTop(int end, int pick) const;

 private:
  int ends_;
  int picks_;
  std::vector<unsigned char> warp_on_top_;  // picks_ x ends_, row-major by pick
};

// The weave matrix of a weave.
WeavePattern MakeWeavePattern(Weave weave);

// The weaves' names (class names, synth.json, --weaves), in declaration order, and the aliases
// ParseWeave also accepts: "twill" (2/2), "satin", "basket_2", "hopsack_3", "rib" (warp).
inline constexpr auto kWeaveNames = MakeEnumNames<Weave>(
    "weave",
    {{Weave::kPlain, "plain"},
     {Weave::kTwill21, "twill_2_1"},
     {Weave::kTwill22, "twill_2_2"},
     {Weave::kTwill31, "twill_3_1"},
     {Weave::kSatin5, "satin_5"},
     {Weave::kBasket2, "basket"},
     {Weave::kHopsack3, "hopsack"},
     {Weave::kRibWarp, "rib_warp"},
     {Weave::kRibWeft, "rib_weft"},
     {Weave::kHerringbone, "herringbone"},
     {Weave::kHoundstooth, "houndstooth"}},
    {{Weave::kTwill22, "twill"},
     {Weave::kSatin5, "satin"},
     {Weave::kBasket2, "basket_2"},
     {Weave::kHopsack3, "hopsack_3"},
     {Weave::kRibWarp, "rib"}});

// kWeaveNames; Parse throws std::invalid_argument listing the known names.
Weave ParseWeave(const std::string& name);
std::string ToString(Weave weave);
// Every weave, in declaration order.
const std::vector<Weave>& AllWeaves();

}  // namespace textile::synth
