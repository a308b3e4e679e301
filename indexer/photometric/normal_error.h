#pragma once

#include <opencv2/core.hpp>

namespace textile::photometric {

// Mean angular error in degrees between two normal maps over a mask (the DiLiGenT measure).
double MeanAngularErrorDeg(const cv::Mat& normal, const cv::Mat& reference, const cv::Mat& mask);

}  // namespace textile::photometric
