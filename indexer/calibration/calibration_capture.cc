#include "indexer/calibration/calibration_capture.h"

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"

namespace textile::calibration {

namespace fs = std::filesystem;

CalibrationCapture ReadCalibrationCapture(const fs::path& dir) {
  CalibrationCapture capture;
  capture.dir = dir;
  const fs::path list = dir / "filenames.txt";
  std::ifstream in(list);
  if (!in) throw CalibrationError(list.string() + ": cannot be read (a calibration capture is a "
                                  "directory with filenames.txt, one image per light)");
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) capture.filenames.push_back(line);
  }
  if (capture.filenames.empty()) throw CalibrationError(list.string() + ": lists no image");
  for (const std::string& name : capture.filenames) {
    try {
      capture.images.push_back(io::ReadLinearImage(dir / name, dir.filename().string()));
    } catch (const SampleError& e) {
      throw CalibrationError((dir / name).string() + ": " + e.cause());
    }
    const cv::Mat& image = capture.images.back();
    if (image.size() != capture.images.front().size())
      throw CalibrationError((dir / name).string() + ": " + std::to_string(image.cols) + "x" +
                             std::to_string(image.rows) + " differs from " +
                             capture.filenames.front() + "'s size");
  }
  const fs::path mask = dir / "mask.png";
  if (fs::exists(mask)) {
    capture.mask = cv::imread(mask.string(), cv::IMREAD_GRAYSCALE);
    if (capture.mask.empty()) throw CalibrationError(mask.string() + ": cannot be decoded");
    if (capture.mask.size() != capture.images.front().size())
      throw CalibrationError(mask.string() + ": its size differs from the images'");
    capture.mask = capture.mask > 127;
  }
  return capture;
}

}  // namespace textile::calibration
