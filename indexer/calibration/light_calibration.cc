#include "indexer/calibration/light_calibration.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "indexer/photometric/photometric_stereo.h"

namespace textile::calibration {
namespace {

constexpr float kLuma[3] = {0.299f, 0.587f, 0.114f};  // Rec. 601, as cv::COLOR_RGB2GRAY

Circle SphereOf(const CalibrationCapture& capture, const char* role, SphereSurface surface) {
  const cv::Mat mask =
      capture.mask.empty() ? FindSphereMask(capture.images, surface) : capture.mask;
  return FitSphereCircle(mask, std::string(role) + " capture " + capture.dir.string() +
                                   (capture.mask.empty() ? " (sphere found in the images)"
                                                         : " (mask.png)"));
}

// The matte target's pixels and their normals.
struct Target {
  std::vector<cv::Point> pixels;
  std::vector<cv::Vec3d> normals;
};

Target MatteTarget(const CalibrationCapture& matte, const CalibrationOptions& options,
                   Circle* circle) {
  Target target;
  if (options.matte_card) {
    for (int y = 0; y < matte.height(); ++y)
      for (int x = 0; x < matte.width(); ++x)
        if (matte.mask.empty() || matte.mask.at<uchar>(y, x)) {
          target.pixels.emplace_back(x, y);
          target.normals.emplace_back(0, 0, 1);
        }
    return target;
  }
  *circle = SphereOf(matte, "matte", SphereSurface::kMatte);
  const double limit = options.matte_rim * circle->radius;
  for (int y = 0; y < matte.height(); ++y)
    for (int x = 0; x < matte.width(); ++x)
      if (std::hypot(x - circle->cx, y - circle->cy) < limit) {
        target.pixels.emplace_back(x, y);
        target.normals.push_back(SphereNormal(*circle, x, y));
      }
  return target;
}

// Fits one light's k_c on the matte target; refuses the light when too few pixels are lit.
void FitIntensity(const cv::Mat& image, const Target& target, const CalibrationOptions& options,
                  LightCalibration* light) {
  double num[3] = {0, 0, 0}, den = 0;
  std::vector<std::pair<float, float>> fitted;  // (observed luma, shading)
  for (size_t k = 0; k < target.pixels.size(); ++k) {
    const double s = target.normals[k].dot(light->direction);
    if (s <= options.min_matte_shading) continue;
    const cv::Vec3f v = image.at<cv::Vec3f>(target.pixels[k]);
    if (std::max({v[0], v[1], v[2]}) >= photometric::kSaturation) continue;
    for (int c = 0; c < 3; ++c) num[c] += v[c] * s;
    den += s * s;
    fitted.emplace_back(kLuma[0] * v[0] + kLuma[1] * v[1] + kLuma[2] * v[2],
                        static_cast<float>(s));
  }
  light->matte_pixels = static_cast<int>(fitted.size());
  if (fitted.size() < 16 || !(den > 0)) {
    light->refused = "the matte target is lit and unsaturated at " +
                     std::to_string(fitted.size()) + " pixels only (overexposed, or the light "
                     "does not reach it)";
    return;
  }
  for (int c = 0; c < 3; ++c) light->intensity[c] = num[c] / den;
  const double k = kLuma[0] * light->intensity[0] + kLuma[1] * light->intensity[1] +
                   kLuma[2] * light->intensity[2];
  double sq = 0, predicted = 0;
  for (const auto& [observed, s] : fitted) {
    sq += (observed - k * s) * (observed - k * s);
    predicted += k * s;
  }
  const double n = static_cast<double>(fitted.size());
  light->fit_residual = predicted > 0 ? std::sqrt(sq / n) / (predicted / n) : 0;
}

}  // namespace

int Calibration::refused() const {
  return static_cast<int>(std::count_if(lights.begin(), lights.end(),
                                        [](const LightCalibration& l) { return !l.accepted(); }));
}

Calibration CalibrateLights(const CalibrationCapture& chrome, const CalibrationCapture* matte,
                            const CalibrationOptions& options) {
  Calibration result;
  result.chrome = SphereOf(chrome, "chrome", SphereSurface::kMirror);
  result.chrome_mask_given = !chrome.mask.empty();
  for (size_t i = 0; i < chrome.images.size(); ++i) {
    LightCalibration light;
    light.filename = chrome.filenames[i];
    light.highlight = FindHighlight(chrome.images[i], result.chrome, options.highlight);
    light.refused = light.highlight.refused;
    if (light.accepted())
      light.direction = cv::normalize(MirrorLightDirection(
          SphereNormal(result.chrome, light.highlight.x, light.highlight.y)));
    result.lights.push_back(std::move(light));
  }
  if (!matte) return result;
  if (matte->images.size() != chrome.images.size())
    throw CalibrationError("matte capture " + matte->dir.string() + ": " +
                           std::to_string(matte->images.size()) + " images, the chrome capture " +
                           std::to_string(chrome.images.size()) + " (one per light in both)");
  result.has_intensities = true;
  const Target target = MatteTarget(*matte, options, &result.matte);
  cv::Vec3d sum(0, 0, 0);
  int accepted = 0;
  for (size_t i = 0; i < result.lights.size(); ++i) {
    LightCalibration& light = result.lights[i];
    if (!light.accepted()) continue;
    FitIntensity(matte->images[i], target, options, &light);
    if (light.accepted()) sum += light.intensity, ++accepted;
  }
  const double mean = accepted ? (sum[0] + sum[1] + sum[2]) / (3.0 * accepted) : 0;
  for (LightCalibration& light : result.lights)
    if (light.accepted() && mean > 0) light.intensity /= mean;
  return result;
}

}  // namespace textile::calibration
