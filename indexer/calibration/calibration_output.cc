#include "indexer/calibration/calibration_output.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace textile::calibration {
namespace {

nlohmann::json CircleJson(const Circle& c) {
  return {{"cx", c.cx}, {"cy", c.cy}, {"radius", c.radius}, {"fit_residual_px", c.residual_px}};
}

void WriteTriples(const std::filesystem::path& path, const Calibration& calibration,
                  bool intensities) {
  std::ofstream out(path);
  for (const LightCalibration& light : calibration.lights) {
    const cv::Vec3d v = intensities ? light.intensity : light.direction;
    char line[96];
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f\n", v[0], v[1], v[2]);
    out << line;
  }
  if (!out) throw CalibrationError(path.string() + ": cannot be written");
}

}  // namespace

nlohmann::json CalibrationJson(const Calibration& calibration) {
  nlohmann::json lights = nlohmann::json::array();
  for (const LightCalibration& light : calibration.lights) {
    const Highlight& h = light.highlight;
    nlohmann::json entry = {
        {"image", light.filename},
        {"highlight", {{"x", h.x}, {"y", h.y}, {"peak", h.peak}, {"pixels", h.pixels},
                       {"saturated_pixels", h.saturated_pixels}, {"spread_px", h.spread_px}}},
        {"accepted", light.accepted()}};
    if (light.accepted())
      entry["direction"] = {light.direction[0], light.direction[1], light.direction[2]};
    if (calibration.has_intensities && light.accepted()) {
      entry["intensity"] = {light.intensity[0], light.intensity[1], light.intensity[2]};
      entry["fit_residual"] = light.fit_residual;
      entry["matte_pixels"] = light.matte_pixels;
    }
    if (!light.accepted()) entry["refused"] = light.refused;
    lights.push_back(std::move(entry));
  }
  nlohmann::json report = {{"chrome_sphere", CircleJson(calibration.chrome)},
                           {"chrome_mask", calibration.chrome_mask_given ? "mask.png" : "found"},
                           {"lights", lights},
                           {"refused", calibration.refused()}};
  if (calibration.matte.radius > 0) report["matte_sphere"] = CircleJson(calibration.matte);
  return report;
}

cv::Mat DrawHighlights(const CalibrationCapture& chrome, const Calibration& calibration) {
  cv::Mat brightest = chrome.images.front().clone();
  for (const cv::Mat& image : chrome.images) brightest = cv::max(brightest, image);
  cv::pow(cv::min(brightest, 1.0), 1 / 2.2, brightest);
  const Circle& c = calibration.chrome;
  const int margin = std::max(4, cvRound(0.12 * c.radius));
  const cv::Rect crop = cv::Rect(cvFloor(c.cx - c.radius) - margin, cvFloor(c.cy - c.radius) - margin,
                                 cvCeil(2 * c.radius) + 2 * margin, cvCeil(2 * c.radius) + 2 * margin) &
                        cv::Rect(0, 0, brightest.cols, brightest.rows);
  const double scale = 560.0 / std::max(crop.width, crop.height);
  cv::Mat rgb8, picture;
  brightest(crop).convertTo(rgb8, CV_8UC3, 255);
  cv::cvtColor(rgb8, picture, cv::COLOR_RGB2BGR);
  cv::resize(picture, picture, cv::Size(), scale, scale, cv::INTER_LINEAR);
  // Pixel centres at integers: image point (x, y) lies at ((x - x0 + 0.5) s - 0.5, ...).
  auto at = [&](double x, double y) {
    return cv::Point2d((x - crop.x + 0.5) * scale - 0.5, (y - crop.y + 0.5) * scale - 0.5);
  };
  constexpr int kShift = 4;  // sub-pixel drawing: coordinates in 1/16 px
  auto fixed = [](cv::Point2d p) { return cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)); };
  cv::circle(picture, fixed(at(c.cx, c.cy)), cvRound(c.radius * scale * 16), cv::Scalar(0, 200, 0),
             1, cv::LINE_AA, kShift);
  for (size_t i = 0; i < calibration.lights.size(); ++i) {
    const LightCalibration& light = calibration.lights[i];
    if (light.highlight.pixels == 0) continue;
    const cv::Scalar colour = light.accepted() ? cv::Scalar(40, 40, 255) : cv::Scalar(0, 150, 255);
    const cv::Point2d p = at(light.highlight.x, light.highlight.y);
    cv::drawMarker(picture, cv::Point(cvRound(p.x), cvRound(p.y)), colour,
                   light.accepted() ? cv::MARKER_CROSS : cv::MARKER_TILTED_CROSS, 9, 1, cv::LINE_AA);
    // Every light's number while they fit; of a larger set every tenth and the refused ones.
    const bool label = calibration.lights.size() <= 32 || i % 10 == 0 || !light.accepted();
    if (label)
      cv::putText(picture, std::to_string(i + 1), cv::Point(cvRound(p.x) + 4, cvRound(p.y) - 4),
                  cv::FONT_HERSHEY_PLAIN, 0.8, colour, 1, cv::LINE_AA);
  }
  return picture;
}

void WriteCalibration(const std::filesystem::path& out, const CalibrationCapture& chrome,
                      const Calibration& calibration) {
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) throw CalibrationError(out.string() + ": cannot be created: " + error.message());
  std::ofstream report(out / "calibration.json");
  report << CalibrationJson(calibration).dump(2) << "\n";
  if (!report) throw CalibrationError((out / "calibration.json").string() + ": cannot be written");
  if (!cv::imwrite((out / "highlights.png").string(), DrawHighlights(chrome, calibration),
                   {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw CalibrationError((out / "highlights.png").string() + ": cannot be written");
  if (calibration.refused() > 0) return;
  WriteTriples(out / "light_directions.txt", calibration, false);
  if (calibration.has_intensities) WriteTriples(out / "light_intensities.txt", calibration, true);
}

}  // namespace textile::calibration
