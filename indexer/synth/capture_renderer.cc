#include "indexer/synth/capture_renderer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "indexer/synth/textile_spec.h"

namespace textile::synth {
namespace {

// Bilinear height at (row, col); wraps when periodic; *inside false when it leaves the image.
double SampleHeight(const cv::Mat& h, double row, double col, bool periodic, bool* inside) {
  const int rows = h.rows, cols = h.cols;
  if (periodic) {
    row = std::fmod(row, rows);
    if (row < 0) row += rows;
    col = std::fmod(col, cols);
    if (col < 0) col += cols;
  } else if (row < 0 || col < 0 || row > rows - 1 || col > cols - 1) {
    *inside = false;
    return 0;
  }
  *inside = true;
  const int r0 = std::min(static_cast<int>(row), rows - 1),
            c0 = std::min(static_cast<int>(col), cols - 1);
  const double fr = row - r0, fc = col - c0;
  const int r1 = periodic ? (r0 + 1) % rows : std::min(r0 + 1, rows - 1);
  const int c1 = periodic ? (c0 + 1) % cols : std::min(c0 + 1, cols - 1);
  const double a = h.at<float>(r0, c0), b = h.at<float>(r0, c1);
  const double c = h.at<float>(r1, c0), d = h.at<float>(r1, c1);
  return (1 - fr) * ((1 - fc) * a + fc * b) + fr * ((1 - fc) * c + fc * d);
}

double Specular(const RenderOptions& o, const cv::Vec3d& n, const cv::Vec3d& l) {
  const cv::Vec3d v(0, 0, 1);
  cv::Vec3d half = l + v;
  half /= cv::norm(half);
  const double nh = std::max(0.0, n.dot(half));
  const double nl = n.dot(l), nv = std::max(1e-6, n[2]);
  if (nl <= 0) return 0;
  if (o.specular_model == SpecularModel::kBlinnPhong) return o.specular * std::pow(nh, o.shininess);
  // Torrance-Sparrow / Cook-Torrance: D Beckmann, G masking-shadowing, F Schlick (F0 = 1).
  const double m2 = o.roughness * o.roughness;
  const double nh2 = std::max(1e-12, nh * nh);
  const double d = std::exp((nh2 - 1) / (nh2 * m2)) / (std::numbers::pi * m2 * nh2 * nh2);
  const double vh = std::max(1e-6, v.dot(half));
  const double g = std::min({1.0, 2 * nh * nv / vh, 2 * nh * nl / vh});
  return o.specular * d * g / (4 * nv);  // the radiance factor; times E in the caller
}

}  // namespace

SpecularModel ParseSpecularModel(const std::string& name) { return kSpecularModelNames.Parse(name); }

std::string ToString(SpecularModel model) { return std::string(kSpecularModelNames.Name(model)); }

double RenderStats::max_saturated_fraction() const {
  return saturated_fraction.empty()
             ? 0
             : *std::max_element(saturated_fraction.begin(), saturated_fraction.end());
}

cv::Mat CastShadowVisibility(const cv::Mat& height, const cv::Vec3d& light_direction, bool periodic,
                             double bias, double step) {
  CV_Assert(height.type() == CV_32FC1 && step > 0);
  cv::Mat visible(height.size(), CV_8UC1, cv::Scalar(255));
  const cv::Vec3d l = light_direction / cv::norm(light_direction);
  const double lxy = std::hypot(l[0], l[1]);
  if (lxy < 1e-9 || l[2] <= 0) return visible;
  const double dcol = l[0] / lxy, drow = -l[1] / lxy, rise = l[2] / lxy;
  double h_min, h_max;
  cv::minMaxLoc(height, &h_min, &h_max);
  cv::parallel_for_(cv::Range(0, height.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      for (int c = 0; c < height.cols; ++c) {
        const double h0 = height.at<float>(r, c);
        // Beyond this distance the ray is above every height of the map.
        const double t_max = (h_max - h0 - bias) / rise;
        for (double t = step; t <= t_max; t += step) {
          bool inside;
          const double h = SampleHeight(height, r + t * drow, c + t * dcol, periodic, &inside);
          if (!inside) break;
          if (h > h0 + t * rise + bias) {
            visible.at<unsigned char>(r, c) = 0;
            break;
          }
        }
      }
    }
  });
  return visible;
}

std::vector<cv::Mat> RenderCaptures(const GroundTruth& truth, const std::vector<Light>& lights,
                                    const RenderOptions& options, RenderStats* stats) {
  CV_Assert(truth.normal.type() == CV_32FC3 && truth.albedo.type() == CV_32FC3 &&
            truth.normal.size() == truth.albedo.size());
  if (options.noise_sigma < 0 || options.full_well < 0 || options.specular < 0 ||
      options.albedo_scale <= 0)
    throw std::invalid_argument(
        "render options: noise, full well and k_s must be >= 0, albedo scale > 0");
  std::vector<cv::Mat> images;
  if (stats) *stats = RenderStats{};
  for (size_t i = 0; i < lights.size(); ++i) {
    const cv::Vec3d l = lights[i].direction / cv::norm(lights[i].direction);
    const cv::Vec3d e = lights[i].intensity;
    cv::Mat visible;
    if (options.cast_shadows && !truth.height.empty())
      visible = CastShadowVisibility(truth.height, l, truth.periodic, options.shadow_bias,
                                     options.shadow_step);
    cv::Mat image(truth.normal.size(), CV_32FC3);
    std::vector<int> clipped(image.rows, 0), shadowed(image.rows, 0);
    const std::uint64_t seed = HashCombine(options.noise_seed, i);
    cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r) {
        // One generator per row keeps the noise independent of the thread split.
        cv::RNG rng(HashCombine(seed, static_cast<std::uint64_t>(r)));
        for (int c = 0; c < image.cols; ++c) {
          const cv::Vec3d n(truth.normal.at<cv::Vec3f>(r, c));
          const cv::Vec3d kd(truth.albedo.at<cv::Vec3f>(r, c));
          const bool lit = visible.empty() || visible.at<unsigned char>(r, c) != 0;
          if (!lit) ++shadowed[r];
          const double shade = lit ? std::max(0.0, n.dot(l)) : 0.0;
          const double spec = lit && options.specular > 0 ? Specular(options, n, l) : 0.0;
          cv::Vec3f out;
          bool clip = false;
          for (int ch = 0; ch < 3; ++ch) {
            double value = (options.albedo_scale * kd[ch] * shade + spec) * e[ch];
            if (value >= 1) clip = true;
            if (options.noise_sigma > 0 || options.full_well > 0) {
              const double var =
                  options.noise_sigma * options.noise_sigma +
                  (options.full_well > 0 ? std::max(0.0, value) / options.full_well : 0.0);
              value += std::sqrt(var) * rng.gaussian(1.0);
            }
            out[ch] = static_cast<float>(std::clamp(value, 0.0, 1.0));
          }
          if (clip) ++clipped[r];
          image.at<cv::Vec3f>(r, c) = out;
        }
      }
    });
    if (stats) {
      const double total = static_cast<double>(image.total());
      long clip_sum = 0, shadow_sum = 0;
      for (int r = 0; r < image.rows; ++r) {
        clip_sum += clipped[r];
        shadow_sum += shadowed[r];
      }
      stats->saturated_fraction.push_back(clip_sum / total);
      stats->shadowed_fraction.push_back(shadow_sum / total);
    }
    images.push_back(image);
  }
  return images;
}

}  // namespace textile::synth
