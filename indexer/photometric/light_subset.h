#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"

namespace textile::photometric {

// Indices of `count` lights spread as evenly as possible over the given directions: greedy
// farthest-point sampling on the sphere, starting from the light nearest the view axis. Used to
// ask how few lights a capture needs ("model no more than a scene needs").
std::vector<int> SpreadLightSubset(const std::vector<cv::Vec3d>& directions, int count);

// The sample restricted to the given lights (images are shared, not copied).
PhotometricSample SelectLights(const PhotometricSample& sample, const std::vector<int>& lights);

}  // namespace textile::photometric
