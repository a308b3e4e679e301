#include "indexer/features/filter_drawing.h"

#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/features/filter_set.h"
#include "indexer/features/method_registry.h"

namespace textile::features {

cv::Mat FilterBankImage(Method method, int size) {
  const std::shared_ptr<const FilterSet> set = GetFilterSet(size, size);
  const SpectrumGeometry& g = set->geometry();
  cv::Mat plane = cv::Mat::zeros(size, size, CV_64FC1);  // FFT index order
  const MethodSpec& spec = Spec(method);
  if (spec.source == MethodSource::kPolarogram) {
    for (int row = 0; row < size; ++row)
      for (int kx = 0; kx < size; ++kx)
        plane.at<double>(row, kx) =
            (PolarogramBin(g.U(kx), g.V(row)) + 1) / double(kPolarogramBins);
  } else {
    const int off = set->Offset(method), count = set->Count(method);
    if (off < 0) throw std::invalid_argument("no filter bank for " + ToString(method));
    for (int f = off; f < off + count; ++f) {
      if (spec.drawn && !spec.drawn(f - off)) continue;
      cv::Mat h = set->FullResponse(f), mag;
      std::vector<cv::Mat> reim;
      cv::split(h, reim);
      cv::magnitude(reim[0], reim[1], mag);
      plane = cv::max(plane, mag);
    }
  }
  // Shift DC to the centre and flip so that v points up.
  cv::Mat centred(size, size, CV_64FC1);
  for (int row = 0; row < size; ++row) {
    for (int kx = 0; kx < size; ++kx) {
      const int x = SpectrumGeometry::Signed(kx, size) + size / 2;
      const int y = size / 2 + SpectrumGeometry::Signed(row, size);  // v = -row: v up
      if (x >= 0 && x < size && y >= 0 && y < size)
        centred.at<double>(y, x) = plane.at<double>(row, kx);
    }
  }
  double max_value = 0;
  cv::minMaxLoc(centred, nullptr, &max_value);
  if (max_value > 0) centred /= max_value;
  return centred;
}

std::vector<std::filesystem::path> DrawFilterBanks(const std::filesystem::path& dir, int size) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written;
  for (const MethodSpec& spec : kMethodRegistry) {
    const bool polar = spec.source == MethodSource::kPolarogram;
    if (spec.source != MethodSource::kFilterBank && !polar) continue;  // nothing to draw
    cv::Mat img = FilterBankImage(spec.method, size), img8, colour;
    img.convertTo(img8, CV_8U, 255.0);
    cv::applyColorMap(img8, colour, polar ? cv::COLORMAP_HSV : cv::COLORMAP_JET);
    const std::filesystem::path path = dir / (std::string(spec.name) + ".png");
    if (!cv::imwrite(path.string(), colour))
      throw std::runtime_error("cannot write " + path.string());
    written.push_back(path);
  }
  return written;
}

}  // namespace textile::features
