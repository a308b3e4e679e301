#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace textile {

// One captured sample as read from disk (docs/formats.md, "Captures"): a DiLiGenT-format directory
// (filenames.txt, light_directions.txt, optional light_intensities.txt and mask.png, 8/16-bit
// PNG or TIFF images, grey or RGB), or a plain image file, which is an albedo-only sample.
struct PhotometricSample {
  std::string id;
  std::filesystem::path source;
  std::vector<std::string> filenames;
  // CV_32FC3 in R, G, B order, linear, scaled to [0, 1] by the file's bit depth; not yet divided
  // by the light intensities. Grey images are replicated into three channels.
  std::vector<cv::Mat> images;
  std::vector<cv::Vec3d> light_directions;   // unit vectors; empty for albedo-only samples
  std::vector<cv::Vec3d> light_intensities;  // RGB per light; 1 when the file is absent
  cv::Mat mask;                              // CV_8UC1, 255 inside; all 255 when absent
  bool albedo_only = false;

  int width() const { return images.empty() ? 0 : images.front().cols; }
  int height() const { return images.empty() ? 0 : images.front().rows; }
  int num_lights() const { return static_cast<int>(light_directions.size()); }
};

}  // namespace textile
