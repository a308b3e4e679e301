#include "indexer/photometric/light_subset.h"

#include <set>

#include <gtest/gtest.h>

#include "indexer/photometric/photometric_stereo.h"
#include "tests/testing/synthetic_capture.h"

namespace textile::photometric {
namespace {

TEST(LightSubset, PicksDistinctWellSpreadLights) {
  // 48 lights: three rings at slants 10, 30 and 50 deg.
  std::vector<cv::Vec3d> lights;
  for (double slant : {10.0, 30.0, 50.0})
    for (const cv::Vec3d& l : textile::testing::RingOfLights(16, slant)) lights.push_back(l);
  for (int count : {3, 4, 8, 16, 48}) {
    const std::vector<int> subset = SpreadLightSubset(lights, count);
    ASSERT_EQ(static_cast<int>(subset.size()), count);
    EXPECT_EQ(std::set<int>(subset.begin(), subset.end()).size(), subset.size());
    std::vector<cv::Vec3d> chosen;
    for (int i : subset) chosen.push_back(lights[i]);
    // Spread subsets stay as well conditioned as the whole set allows (the 10-deg ring alone is not).
    EXPECT_LT(LightConditionNumber(chosen), 5.0) << count;
  }
  EXPECT_EQ(SpreadLightSubset(lights, 100).size(), lights.size());
}

TEST(LightSubset, SelectLightsKeepsImagesAndIntensitiesAligned) {
  textile::testing::Heightfield field;
  const auto sample = textile::testing::Capture(field, textile::testing::RingOfLights(6, 40), {});
  const PhotometricSample subset = SelectLights(sample, {1, 4});
  ASSERT_EQ(subset.num_lights(), 2);
  EXPECT_EQ(subset.light_directions[1], sample.light_directions[4]);
  EXPECT_EQ(subset.images[0].data, sample.images[1].data);
}

}  // namespace
}  // namespace textile::photometric
