#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace textile::render {

// A rendered image (CV_8UC4 RGBA, row 0 at the top) as PNG bytes: RGBA when `alpha`, else RGB
// (libpng drops the fourth byte). Rows go unfiltered into zlib at `level`: on renders (flat
// backgrounds, repeated texture) that is as small as libpng's adaptive filters and half the time
// of OpenCV's imencode (512 x 512 teapot: 3.7 vs 7.4 ms CPU).
std::string EncodePng(const cv::Mat& rgba, bool alpha, int level);

}  // namespace textile::render
