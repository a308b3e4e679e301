#include "indexer/core/photometric_sample_writer.h"

#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace textile {

void WritePhotometricSample(const std::filesystem::path& dir, const PhotometricSample& sample) {
  std::filesystem::create_directories(dir);
  std::ofstream names(dir / "filenames.txt"), lights(dir / "light_directions.txt"),
      intensities(dir / "light_intensities.txt");
  lights.precision(9);
  intensities.precision(9);
  for (size_t i = 0; i < sample.images.size(); ++i) {
    cv::Mat bgr, u16;
    cv::cvtColor(sample.images[i], bgr, cv::COLOR_RGB2BGR);
    bgr.convertTo(u16, CV_16UC3, 65535.0);
    if (!cv::imwrite((dir / sample.filenames[i]).string(), u16))
      throw std::runtime_error("cannot write " + (dir / sample.filenames[i]).string());
    names << sample.filenames[i] << "\n";
    const cv::Vec3d& l = sample.light_directions[i];
    lights << l[0] << " " << l[1] << " " << l[2] << "\n";
    const cv::Vec3d e = i < sample.light_intensities.size() ? sample.light_intensities[i] : cv::Vec3d(1, 1, 1);
    intensities << e[0] << " " << e[1] << " " << e[2] << "\n";
  }
  if (!sample.mask.empty() && cv::countNonZero(sample.mask) != static_cast<int>(sample.mask.total()))
    cv::imwrite((dir / "mask.png").string(), sample.mask);
}

}  // namespace textile
