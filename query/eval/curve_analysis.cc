#include "query/eval/curve_analysis.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace textile::eval {

std::string BreakRule::Describe() const {
  if (higher_is_worse) return factor == 2 ? "error doubles" : "error grows " + std::to_string(factor) + "x";
  return factor == 0.9 ? "mAP falls by a tenth" : "value falls to " + std::to_string(factor) + "x";
}

std::optional<BreakingPoint> FindBreakingPoint(std::span<const double> x, std::span<const double> y,
                                               int reference, int step, const BreakRule& rule) {
  if (x.size() != y.size()) throw std::invalid_argument("FindBreakingPoint: x and y differ in length");
  if (reference < 0 || reference >= int(x.size()) || (step != 1 && step != -1))
    throw std::invalid_argument("FindBreakingPoint: bad reference or step");
  const double y0 = y[reference];
  if (!std::isfinite(y0)) return std::nullopt;
  const double threshold = rule.factor * y0;
  const auto broken = [&](double v) {
    return rule.higher_is_worse ? v >= threshold : v <= threshold;
  };
  for (int i = reference + step; i >= 0 && i < int(x.size()); i += step) {
    if (!std::isfinite(y[i])) return BreakingPoint{x[i], true};
    if (!broken(y[i])) continue;
    const int prev = i - step;
    const double dy = y[i] - y[prev];
    const double t = dy == 0 ? 1 : std::clamp((threshold - y[prev]) / dy, 0.0, 1.0);
    return BreakingPoint{x[prev] + t * (x[i] - x[prev]), false};
  }
  return std::nullopt;
}

std::vector<int> ParetoFront(std::span<const double> cost, std::span<const double> value) {
  if (cost.size() != value.size()) throw std::invalid_argument("ParetoFront: sizes differ");
  std::vector<int> order;
  for (int i = 0; i < int(cost.size()); ++i)
    if (std::isfinite(cost[i]) && std::isfinite(value[i])) order.push_back(i);
  // Cheapest first; equal cost: the better value first, so it dominates the rest of its cost.
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (cost[a] != cost[b]) return cost[a] < cost[b];
    if (value[a] != value[b]) return value[a] > value[b];
    return a < b;
  });
  std::vector<int> front;
  double best = -INFINITY;
  for (int i : order) {
    if (value[i] > best) {
      front.push_back(i);
      best = value[i];
    }
  }
  return front;
}

int CheapestWithin(std::span<const double> cost, std::span<const double> value, double tolerance) {
  if (cost.size() != value.size()) throw std::invalid_argument("CheapestWithin: sizes differ");
  double best = -INFINITY;
  for (size_t i = 0; i < value.size(); ++i)
    if (std::isfinite(cost[i]) && std::isfinite(value[i])) best = std::max(best, value[i]);
  int chosen = -1;
  for (int i = 0; i < int(value.size()); ++i) {
    if (!std::isfinite(cost[i]) || !std::isfinite(value[i]) || value[i] < (1 - tolerance) * best)
      continue;
    if (chosen < 0 || cost[i] < cost[chosen] || (cost[i] == cost[chosen] && value[i] > value[chosen]))
      chosen = i;
  }
  return chosen;
}

}  // namespace textile::eval

namespace textile::eval {

void Sweep::FindBreaks() {
  for (SweepCurve& c : curves) {
    c.below = search_below ? FindBreakingPoint(x, c.y, reference, -1, rule) : std::nullopt;
    c.above = search_above ? FindBreakingPoint(x, c.y, reference, +1, rule) : std::nullopt;
  }
}

}  // namespace textile::eval
