#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace textile::eval {

// Where a method fails (docs/evaluation.md, "Stability"): the value of a swept parameter at which a
// measure has worsened by a given factor from its value at a reference setting, moving away from
// the reference in one direction. Photometric errors break where they double (factor 2, higher
// is worse); retrieval breaks where mAP falls by a tenth of its reference value (factor 0.9,
// lower is worse). The crossing is interpolated linearly between the two sweep points around
// it; a point whose measure is NaN (the method refused the input, e.g. coplanar lights) breaks
// at that point's value.
struct BreakRule {
  bool higher_is_worse = true;
  double factor = 2;
  std::string Describe() const;  // "error doubles", "mAP falls by a tenth"
};
inline constexpr BreakRule kErrorDoubles{true, 2.0};
inline constexpr BreakRule kMapFallsByATenth{false, 0.9};

struct BreakingPoint {
  double x = 0;
  bool refused = false;  // the method refused the input there (NaN measure)
};

// `x` ascending; `reference` indexes the reference setting; `step` +1 searches towards larger
// x, -1 towards smaller. nullopt: the measure stays within the threshold over the whole sweep
// (or the reference itself is NaN).
std::optional<BreakingPoint> FindBreakingPoint(std::span<const double> x, std::span<const double> y,
                                               int reference, int step, const BreakRule& rule);

// Indices of the Pareto-optimal points when a lower cost and a higher value are better: a point
// is on the front when no other point has cost <= and value >= with one of them strict. Sorted
// by ascending cost (ties by index). Points with a non-finite cost or value are never on it.
std::vector<int> ParetoFront(std::span<const double> cost, std::span<const double> value);

// The cheapest point whose value is within `tolerance` (relative) of the best value: value >=
// (1 - tolerance) * best; ties in cost by the higher value, then by index. -1 when there is no
// finite point.
int CheapestWithin(std::span<const double> cost, std::span<const double> value, double tolerance);

}  // namespace textile::eval

namespace textile::eval {

// One stability sweep: a measure of several methods (curves) against one swept parameter, with
// each curve's breaking points on either side of the reference setting.
struct SweepCurve {
  std::string name;
  std::vector<double> y;  // one per x; NaN: refused / failed there
  std::optional<BreakingPoint> below, above;  // towards smaller / larger x
};

struct Sweep {
  std::string id;       // file stem of its chart and CSV: "ps_noise"
  std::string title;    // chart title
  std::string x_label;  // with unit: "noise sigma (% of full scale)"
  std::string y_label;  // with unit: "mean angular error (deg)"
  std::vector<double> x;  // ascending
  int reference = 0;      // index of the reference setting
  bool search_below = false, search_above = true;
  BreakRule rule = kErrorDoubles;
  bool log_x = false;
  std::vector<SweepCurve> curves;
  // An extra measured quantity per x shown in the report's table (condition number, shadowed
  // fraction); empty when none.
  std::string aux_label;
  std::vector<double> aux;

  // Fills every curve's breaking points by `rule`.
  void FindBreaks();
};

}  // namespace textile::eval
