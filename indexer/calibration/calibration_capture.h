#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

// Light calibration of a capture rig from pictures of a mirror sphere (the lights' directions)
// and of a matte white sphere or card (their relative intensities): the usual practice of
// photometric stereo rigs (e.g. the DiLiGenT benchmark, Shi et al., CVPR 2016).
namespace textile::calibration {

// A calibration capture does not name what it asked for; this error names the directory or file.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One calibration capture in the DiLiGenT layout: filenames.txt (one image per light, in the
// order of the sample captures), the images, and an optional mask.png of the sphere or card.
struct CalibrationCapture {
  std::filesystem::path dir;
  std::vector<std::string> filenames;
  std::vector<cv::Mat> images;  // CV_32FC3 linear R, G, B in [0, 1] (io::ReadLinearImage)
  cv::Mat mask;                 // CV_8UC1 255 inside; empty when the directory has none
  int width() const { return images.empty() ? 0 : images.front().cols; }
  int height() const { return images.empty() ? 0 : images.front().rows; }
};

// Reads DIR; throws CalibrationError naming the file and the cause (no filenames.txt, an empty
// list, an unreadable image, images or mask of different sizes).
CalibrationCapture ReadCalibrationCapture(const std::filesystem::path& dir);

}  // namespace textile::calibration
