#include "indexer/photometric/light_subset.h"

#include <algorithm>
#include <limits>

namespace textile::photometric {

std::vector<int> SpreadLightSubset(const std::vector<cv::Vec3d>& directions, int count) {
  const int n = static_cast<int>(directions.size());
  count = std::clamp(count, 0, n);
  std::vector<int> chosen;
  if (count == 0) return chosen;
  int first = 0;
  for (int i = 1; i < n; ++i)
    if (directions[i][2] > directions[first][2]) first = i;
  chosen.push_back(first);
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(chosen.size()) < count) {
    const cv::Vec3d& last = directions[chosen.back()];
    int best = -1;
    for (int i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], cv::norm(directions[i] - last));
      if (std::find(chosen.begin(), chosen.end(), i) == chosen.end() &&
          (best < 0 || nearest[i] > nearest[best]))
        best = i;
    }
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

PhotometricSample SelectLights(const PhotometricSample& sample, const std::vector<int>& lights) {
  PhotometricSample subset;
  subset.id = sample.id;
  subset.source = sample.source;
  subset.mask = sample.mask;
  subset.albedo_only = sample.albedo_only;
  for (int i : lights) {
    subset.filenames.push_back(sample.filenames[i]);
    subset.images.push_back(sample.images[i]);
    subset.light_directions.push_back(sample.light_directions[i]);
    subset.light_intensities.push_back(sample.light_intensities[i]);
  }
  return subset;
}

}  // namespace textile::photometric
