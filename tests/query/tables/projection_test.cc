#include "query/tables/projection.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "indexer/features/distance.h"
#include "indexer/features/polarogram.h"

namespace textile::query {
namespace {

constexpr int kBins = features::kPolarogramBins;

features::FeatureVector PolarogramExample() {
  features::FeatureVector v;
  v.method = features::Method::kPolarogram;
  v.data = features::DataType::kGradient;
  v.values.assign(kBins, 0.f);
  v.axis = features::kPolarogramAxis;
  v.parts = {{features::Method::kPolarogram, 0, kBins, features::kPolarogramAxis}};
  return v;
}

// Polarogram-like rows: a few smooth base curves (lobes at random angles), each row one of them
// circularly shifted, scaled and with noise, so the lower-bound space has principal axes.
std::vector<std::vector<float>> PolarRows(int count, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0, 1);
  std::vector<std::vector<double>> bases(6, std::vector<double>(kBins));
  for (auto& base : bases) {
    const int lobes = 1 + int(uniform(rng) * 4);
    for (int l = 0; l < lobes; ++l) {
      const double centre = uniform(rng) * kBins, width = 3 + 20 * uniform(rng);
      const double height = 1 + 5 * uniform(rng);
      for (int i = 0; i < kBins; ++i) {
        double d = std::abs(i - centre);
        d = std::min(d, kBins - d);
        base[i] += height * std::exp(-0.5 * d * d / (width * width));
      }
    }
  }
  std::vector<std::vector<float>> rows;
  for (int r = 0; r < count; ++r) {
    const auto& base = bases[r % bases.size()];
    const int shift = int(uniform(rng) * kBins);
    const double scale = 0.5 + uniform(rng);
    std::vector<float> row(kBins);
    for (int i = 0; i < kBins; ++i)
      row[i] = float(scale * base[(i + shift) % kBins] + 0.1 * normal(rng));
    rows.push_back(row);
  }
  return rows;
}

double Norm(const std::vector<float>& v) {
  double sq = 0;
  for (float x : v) sq += double(x) * x;
  return std::sqrt(sq);
}

double Distance(const std::vector<float>& a, const std::vector<float>& b) {
  double sq = 0;
  for (size_t i = 0; i < a.size(); ++i) sq += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(sq);
}

struct Fixture {
  std::shared_ptr<const TableLayout> layout =
      std::make_shared<const TableLayout>(PolarogramExample());
  FeatureTable table{layout};
  TableProjection map;

  explicit Fixture(int axes) {
    std::mt19937_64 rng(7);
    const auto rows = PolarRows(600, rng);
    table.Reserve(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) table.Append(uint32_t(r), rows[r]);
    table.Finalize();
    map = ComputeProjection(table, axes, 4096);
  }
  std::vector<float> Lb(const std::vector<float>& values) const {
    std::vector<float> embedding(layout->embedding_dims()), lb(layout->lb_dims());
    layout->Embed(values, embedding);
    layout->LowerBoundVector(values, embedding, lb);
    return lb;
  }
  std::vector<float> F(const std::vector<float>& lb) const {
    std::vector<float> out(map.dims);
    map.Apply(lb.data(), out.data());
    return out;
  }
};

TEST(TableProjection, AxesThenTheResidualWhenTheAxesDoNotSpanTheSpace) {
  Fixture f(8);
  EXPECT_EQ(f.map.axes, 8);
  EXPECT_EQ(f.map.dims, 9);
  EXPECT_EQ(f.map.lb_dims, f.layout->lb_dims());
  ASSERT_EQ(f.map.rows.size(), size_t(f.table.rows()) * 9);
  // The table's rows are f of their lower-bound vectors.
  std::vector<float> lb(f.layout->lb_dims());
  for (uint32_t r = 0; r < f.table.rows(); r += 37) {
    f.table.LowerBoundVector(r, lb);
    const auto expected = f.F(lb);
    for (int j = 0; j < 9; ++j) EXPECT_FLOAT_EQ(f.map.rows[size_t(r) * 9 + j], expected[j]);
  }
  // Axes that span the space need no residual.
  Fixture all(100000);
  EXPECT_EQ(all.map.axes, all.layout->lb_dims());
  EXPECT_EQ(all.map.dims, all.map.axes);
}

// f is 1-Lipschitz: ||f(x) - f(y)|| <= ||x - y|| for any vectors of the space (not only
// embeddings), within float rounding (1e-6 of the norms: ten times below the searcher's margin).
TEST(TableProjection, NeverExpandsOnRandomAndAdversarialVectors) {
  Fixture f(8);
  const int d = f.map.lb_dims;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<std::vector<float>> points;
  std::vector<float> lb(d);
  for (uint32_t r = 0; r < f.table.rows(); r += 5) {
    f.table.LowerBoundVector(r, lb);
    points.push_back(lb);
  }
  auto axis = [&](int a) {  // the a-th axis of U as a vector of the space
    std::vector<float> v(d);
    for (int j = 0; j < d; ++j) v[j] = float(f.map.matrix[size_t(a) * d + j]);
    return v;
  };
  // A direction outside the axes: a random vector minus its part along them.
  std::vector<double> perp(d);
  for (double& x : perp) x = normal(rng);
  for (int a = 0; a < f.map.axes; ++a) {
    double dot = 0;
    for (int j = 0; j < d; ++j) dot += perp[j] * f.map.matrix[size_t(a) * d + j];
    for (int j = 0; j < d; ++j) perp[j] -= dot * f.map.matrix[size_t(a) * d + j];
  }
  const size_t rows = points.size();
  for (size_t i = 0; i < rows; i += 7) {
    const auto& x = points[i];
    for (double t : {1e-3, 1.0, 30.0}) {  // moved only outside the axes, only along one
      std::vector<float> out = x, along = x;
      const auto a0 = axis(int(i) % f.map.axes);
      for (int j = 0; j < d; ++j) out[j] += float(t * perp[j]), along[j] += float(t * a0[j]);
      points.push_back(out);
      points.push_back(along);
    }
    std::vector<float> negated = x, huge = x, tiny = x, spike(d, 0.f);
    for (int j = 0; j < d; ++j) negated[j] = -x[j], huge[j] *= 1e6f, tiny[j] *= 1e-6f;
    spike[i % d] = float(Norm(x));
    points.push_back(negated);
    points.push_back(huge);
    points.push_back(tiny);
    points.push_back(spike);
  }
  points.push_back(std::vector<float>(d, 0.f));
  int checked = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const auto fi = f.F(points[i]);
    for (size_t j = i + 1; j < points.size(); j += 3) {
      const auto fj = f.F(points[j]);
      const double bound = Distance(fi, fj), exact = Distance(points[i], points[j]);
      ASSERT_LE(bound, exact + 1e-6 * (Norm(points[i]) + Norm(points[j])))
          << "points " << i << " and " << j;
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
  // Tight where the residual carries it: f(0) = 0 and ||f(x)|| = ||x|| up to the contraction,
  // and a move outside the axes keeps its whole length when it only grows the residual.
  const auto zero = f.F(std::vector<float>(d, 0.f));
  for (size_t i = 0; i < rows; i += 11) {
    EXPECT_NEAR(Distance(f.F(points[i]), zero), Norm(points[i]), 1e-5 * Norm(points[i]));
  }
  std::vector<float> base(d, 0.f), moved(d);
  for (int j = 0; j < d; ++j) base[j] = float(3 * perp[j]), moved[j] = float(5 * perp[j]);
  EXPECT_NEAR(Distance(f.F(base), f.F(moved)), Distance(base, moved), 1e-5 * Norm(moved));
}

// And so it bounds the offset-invariant distance of the vectors themselves: rows against
// rotated and perturbed copies (the distance 0 of an exact rotation included) and other rows.
TEST(TableProjection, BoundsTheOffsetInvariantDistance) {
  Fixture f(8);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<int> shift_of(0, kBins - 1);
  const auto queries = PolarRows(40, rng);
  int tight = 0;
  for (const auto& q : queries) {
    const auto fq = f.F(f.Lb(q));
    for (double noise : {0.0, 0.05, 1.0}) {
      std::vector<float> copy(kBins);
      const int shift = shift_of(rng);
      for (int i = 0; i < kBins; ++i) copy[i] = float(q[(i + shift) % kBins] + noise * normal(rng));
      const double exact = features::OffsetInvariantDistance(q, copy, f.layout->parts(),
                                                             f.layout->method())
                               .distance;
      const double bound = Distance(fq, f.F(f.Lb(copy)));
      ASSERT_LE(bound, exact + 1e-6 * (Norm(q) + Norm(copy))) << "noise " << noise;
      if (noise == 0) {
        EXPECT_LE(bound, 1e-5 * Norm(q));
      }
    }
    for (uint32_t r = 0; r < f.table.rows(); r += 13) {
      const std::vector<float> row(f.table.values(r), f.table.values(r) + kBins);
      const double exact = f.layout->Distance(q, row).distance;
      const double bound = Distance(fq, f.F(f.Lb(row)));
      ASSERT_LE(bound, exact + 1e-6 * (Norm(q) + Norm(row))) << "row " << r;
      tight += bound > 0.5 * exact;
    }
  }
  EXPECT_GT(tight, 0);  // a bound, not 0
}

}  // namespace
}  // namespace textile::query
