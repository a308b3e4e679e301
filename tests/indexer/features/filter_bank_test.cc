// Properties of the filter definitions and the per-size filter set.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "indexer/features/filter_drawing.h"
#include "indexer/features/filter_set.h"
#include "indexer/features/gabor.h"
#include "indexer/features/leung_malik.h"
#include "indexer/features/mr8.h"
#include "indexer/features/polarogram.h"
#include "indexer/features/ring.h"
#include "indexer/features/schmid.h"
#include "indexer/features/wedge.h"
#include "tests/testing/temp_dir.h"

namespace textile::features {
namespace {

TEST(FilterBanks, ThesisFilterCounts) {
  EXPECT_EQ(RingFilters().size(), 20u);
  EXPECT_EQ(WedgeFilters().size(), 20u);
  EXPECT_EQ(GaborFilters().size(), 30u);
  EXPECT_EQ(SchmidFilters().size(), 13u);
  EXPECT_EQ(LeungMalikFilters().size(), 48u);
  EXPECT_EQ(Mr8Filters().size(), 38u);
}

TEST(FilterBanks, KernelsAreZeroMeanUnitL1) {
  for (const auto& bank : {SchmidFilters(), LeungMalikFilters(), Mr8Filters()}) {
    for (const FilterSpec& f : bank) {
      ASSERT_TRUE(f.is_kernel());
      EXPECT_EQ(f.kernel.rows, 49);
      EXPECT_NEAR(cv::sum(f.kernel)[0], 0, 1e-12) << f.name;
      EXPECT_NEAR(cv::norm(f.kernel, cv::NORM_L1), 1, 1e-12) << f.name;
    }
  }
}

TEST(FilterBanks, RingsPeakAtTheirRadius) {
  const auto rings = RingFilters();
  EXPECT_DOUBLE_EQ(rings[6].response(0.30, 0), 1.0);
  EXPECT_DOUBLE_EQ(rings[6].response(0, -0.30), 1.0);
  EXPECT_NEAR(rings[6].response(0.3125, 0), std::exp(-0.5), 1e-12);  // one sigma away
}

TEST(FilterBanks, WedgesAndGaborAreOrientedModulo180) {
  const auto wedges = WedgeFilters();
  const double c = std::cos(M_PI / 10), s = std::sin(M_PI / 10);  // 18 deg: wedge 2's centre
  EXPECT_DOUBLE_EQ(wedges[2].response(0.5 * c, 0.5 * s), 1.0);
  EXPECT_NEAR(wedges[2].response(-0.5 * c, -0.5 * s), 1.0, 1e-12);  // 198 deg: same wedge
  EXPECT_EQ(wedges[0].response(0, 0), 0.0);                         // DC has no angle
  const auto gabor = GaborFilters();  // band 0 (r_c = 3/4), orientation 2 (60 deg)
  EXPECT_NEAR(gabor[2].response(0.75 * 0.5, 0.75 * std::sqrt(3) / 2), 1.0, 1e-12);
  EXPECT_LT(gabor[2].response(0.75, 0), 1e-3);
}

TEST(FilterBanks, LeungMalikOrientationsTurnCounterClockwise) {
  // Edge filter 1 (30 deg) equals edge filter 0 turned by +30 deg: compare energies at
  // frequencies turned by the same angle.
  const FilterSet set(64, 64);
  const int off = set.Offset(Method::kLeungMalik);
  cv::Mat h0 = set.FullResponse(off), h1 = set.FullResponse(off + 1);
  const SpectrumGeometry& g = set.geometry();
  // The peak of |H0| sits on the v axis (a horizontal edge detector); |H1|'s peak 30 deg further.
  double best0 = 0, best1 = 0, ang0 = 0, ang1 = 0;
  for (int r = 0; r < 64; ++r)
    for (int k = 0; k < 64; ++k) {
      const double a0 = cv::norm(h0.at<cv::Vec2d>(r, k)), a1 = cv::norm(h1.at<cv::Vec2d>(r, k));
      const double ang = FrequencyAngleDeg(g.U(k), g.V(r));
      if (ang >= 180) continue;
      if (a0 > best0) {
        best0 = a0;
        ang0 = ang;
      }
      if (a1 > best1) {
        best1 = a1;
        ang1 = ang;
      }
    }
  EXPECT_NEAR(ang0, 90, 8);
  EXPECT_NEAR(ang1, 120, 8);
}

TEST(FilterSet, HalfSpectrumWeightsCountMirroredColumnsTwice) {
  // A flat unit power spectrum: the ring energies must equal (1/N) sum over the full plane of
  // |H|^2, evaluated directly.
  for (const cv::Size size : {cv::Size(32, 32), cv::Size(33, 20)}) {
    const FilterSet set(size.height, size.width);
    const SpectrumGeometry& g = set.geometry();
    std::vector<float> power(size_t(g.num_half_bins()) * FilterSet::kLanes, 1.f);
    std::vector<double> e(size_t(set.num_filters()) * FilterSet::kLanes);
    set.Energies(power.data(), e.data());
    const auto rings = RingFilters();
    for (int f = 0; f < 20; ++f) {
      double full = 0;
      for (int r = 0; r < g.rows; ++r)
        for (int k = 0; k < g.cols; ++k) full += std::pow(rings[f].response(g.U(k), g.V(r)), 2);
      EXPECT_NEAR(e[size_t(set.Offset(Method::kRing) + f) * FilterSet::kLanes],
                  full / g.num_pixels(), 1e-6 * full / g.num_pixels() + 1e-12);
    }
    // The polarogram partitions every non-DC frequency.
    std::vector<double> pol(size_t(kPolarogramBins) * FilterSet::kLanes);
    set.Polarogram(power.data(), pol.data());
    double total = 0;
    for (int b = 0; b < kPolarogramBins; ++b) total += pol[size_t(b) * FilterSet::kLanes];
    EXPECT_NEAR(total * g.num_pixels(), g.num_pixels() - 1, 1e-6);
  }
}

// The polar form a FilterSet evaluates and the (u, v) form the reference path and the drawings
// use are the same function, bit for bit, DC and the axes included.
TEST(FilterBanks, PolarAndCartesianResponsesAgreeExactly) {
  std::vector<FilterSpec> banks[] = {RingFilters(), WedgeFilters(), GaborFilters()};
  for (const auto& bank : banks)
    for (const FilterSpec& spec : bank) {
      ASSERT_TRUE(spec.polar_response) << spec.name;
      for (double u = -1; u <= 1; u += 0.125)
        for (double v = -1; v <= 1; v += 0.0625)
          ASSERT_EQ(spec.response(u, v), spec.polar_response(std::hypot(u, v), FrequencyAngleDeg(u, v)))
              << spec.name << " at " << u << ", " << v;
    }
}

TEST(FilterBanks, ExpFlushingUnderflowIsStdExp) {
  for (double x = -800; x <= 5; x += 0.37) EXPECT_EQ(ExpFlushingUnderflow(x), std::exp(x)) << x;
  for (double x : {-745.0, -745.1, -745.13, -745.14, -745.2, -745.9, -746.0, -746.1, -1e6})
    EXPECT_EQ(ExpFlushingUnderflow(x), std::exp(x)) << x;
  EXPECT_FALSE(std::signbit(ExpFlushingUnderflow(-1e6)));
}

TEST(FilterSet, CachedPerSize) {
  EXPECT_EQ(GetFilterSet(40, 30).get(), GetFilterSet(40, 30).get());
  EXPECT_NE(GetFilterSet(40, 30).get(), GetFilterSet(30, 40).get());
}

TEST(FilterDrawing, OnePngPerBankWithDcInTheCentre) {
  const testing::TempDir dir("filter_drawing");
  const auto written = DrawFilterBanks(dir.path(), 64);
  EXPECT_EQ(written.size(), 8u);
  for (const auto& p : written) EXPECT_FALSE(cv::imread(p.string()).empty()) << p;
  // Ring bank: the r_c = 0 ring is brightest at DC (centre); wedge: DC is 0.
  const cv::Mat ring = FilterBankImage(Method::kRing, 64);
  EXPECT_NEAR(ring.at<double>(32, 32), 1.0, 1e-9);
  const cv::Mat wedge = FilterBankImage(Method::kWedge, 64);
  EXPECT_EQ(wedge.at<double>(32, 32), 0.0);
  // Gabor orientation 0 lobes lie on the u axis (centre row), the 3/4-Nyquist band at x = 32 + 24.
  const cv::Mat gabor = FilterBankImage(Method::kGabor, 64);
  EXPECT_NEAR(gabor.at<double>(32, 56), 1.0, 0.02);
}

}  // namespace
}  // namespace textile::features
