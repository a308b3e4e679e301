#include "indexer/synth/heightfield.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace textile::synth {
namespace {

int Mod(int a, int n) { return ((a % n) + n) % n; }

// C1 smooth maximum (Quilez, "smooth minimum", 2013): equals max(a, b) once |a - b| >= k.
// *weight_a is a's share, used to blend the albedo the same way.
double SmoothMax(double a, double b, double k, double* weight_a) {
  const double w = std::clamp(0.5 + 0.5 * (a - b) / k, 0.0, 1.0);
  *weight_a = w;
  return b + (a - b) * w + k * w * (1 - w);
}

// Smooth 1D value noise in [0, 1]: hashed lattice values, smoothstep-interpolated; the lattice
// index wraps at `period` so repeating textiles stay periodic.
double ValueNoise(std::uint64_t seed, std::int64_t key, double x, int period) {
  const double f = std::floor(x);
  const int i = static_cast<int>(f);
  const double t = x - f;
  const double s = t * t * (3 - 2 * t);
  const double a = HashUniform(seed, key, Mod(i, period));
  const double b = HashUniform(seed, key, Mod(i + 1, period));
  return a + (b - a) * s;
}

// Exact cos/sin for multiples of 90 deg so that quarter turns map pixel centres onto pixel
// centres bit for bit.
void CosSin(double deg, double* c, double* s) {
  const double r = std::fmod(std::fmod(deg, 360.0) + 360.0, 360.0);
  if (r == 0) {
    *c = 1;
    *s = 0;
    return;
  }
  if (r == 90) {
    *c = 0;
    *s = 1;
    return;
  }
  if (r == 180) {
    *c = -1;
    *s = 0;
    return;
  }
  if (r == 270) {
    *c = 0;
    *s = -1;
    return;
  }
  *c = std::cos(deg * std::numbers::pi / 180);
  *s = std::sin(deg * std::numbers::pi / 180);
}

}  // namespace

WovenSurface::WovenSurface(const TextileSpec& spec)
    : spec_(spec), pattern_(MakeWeavePattern(spec.weave)) {
  spec_.Validate();
  const double mean_spacing = 0.5 * (spec_.warp_spacing + spec_.weft_spacing);
  const double thickness = spec_.thickness * mean_spacing;
  auto make_yarns = [&](int count, double spacing, double width, std::uint64_t salt) {
    std::vector<Yarn> yarns(count);
    for (int k = 0; k < count; ++k) {
      auto r = [&](int which) { return 2 * HashUniform(spec_.seed ^ salt, k, which) - 1; };
      yarns[k].offset = spec_.jitter * spacing * r(0);
      yarns[k].half_width = 0.5 * width * spacing * (1 + spec_.jitter * r(1));
      yarns[k].thickness = thickness * (1 + 2 * spec_.jitter * r(2));
      yarns[k].phase = std::numbers::pi * r(3);
      yarns[k].dye = 0.75 * spec_.albedo_noise * r(4);
    }
    return yarns;
  };
  warps_ = make_yarns(spec_.WarpCycle(), spec_.warp_spacing, spec_.warp_width, 0xa11ce);
  wefts_ = make_yarns(spec_.WeftCycle(), spec_.weft_spacing, spec_.weft_width, 0xb0b);
  crimp_px_ = spec_.crimp * thickness;
  floor_height_ = -crimp_px_ - 0.15 * thickness;
  blend_px_ = 0.2 * thickness;
  cv::Vec3d mean(0, 0, 0);
  for (const cv::Vec3f& c : spec_.warp_colours)
    mean += cv::Vec3d(c) / double(spec_.warp_colours.size());
  floor_albedo_ = 0.35 * mean;  // the darker ground seen through the gaps
  twist_tan_ = std::tan(spec_.twist_angle_deg * std::numbers::pi / 180);
  // Streak lattices along a yarn count crossings and wrap with the textile's repeat.
  const cv::Size2d repeat = spec_.RepeatPixels();
  warp_along_period_ =
      std::max(1, static_cast<int>(std::lround(repeat.height / spec_.weft_spacing)));
  weft_along_period_ =
      std::max(1, static_cast<int>(std::lround(repeat.width / spec_.warp_spacing)));
}

double WovenSurface::Crimp(int yarn, int cross_floor, double frac, bool warp) const {
  // Warp end `yarn` sits at +crimp over picks where it is on top and at -crimp under the others,
  // and moves between them along half a cosine (weft: the opposite).
  const bool over0 =
      warp ? pattern_.WarpOnTop(yarn, cross_floor) : !pattern_.WarpOnTop(cross_floor, yarn);
  const bool over1 =
      warp ? pattern_.WarpOnTop(yarn, cross_floor + 1) : !pattern_.WarpOnTop(cross_floor + 1, yarn);
  const double s0 = over0 ? 1.0 : -1.0, s1 = over1 ? 1.0 : -1.0;
  return crimp_px_ * (s0 + (s1 - s0) * 0.5 * (1 - std::cos(std::numbers::pi * frac)));
}

WovenSurface::Layer WovenSurface::YarnLayer(double across, double along, bool warp) const {
  // Warp ends are spaced along u and run along v (across = u); weft picks the other way round.
  const double spacing_across = warp ? spec_.warp_spacing : spec_.weft_spacing;
  const double spacing_along = warp ? spec_.weft_spacing : spec_.warp_spacing;
  const std::vector<Yarn>& yarns = warp ? warps_ : wefts_;
  const int k0 = static_cast<int>(std::floor(across / spacing_across));
  // Between tubes the layer is the ground itself, so it is continuous where a tube begins.
  Layer best{floor_height_, 1, k0};
  const double t = along / spacing_along - 0.5;
  const int crossing = static_cast<int>(std::floor(t));
  for (int k = k0 - 1; k <= k0 + 1; ++k) {
    const Yarn& y = yarns[Mod(k, static_cast<int>(yarns.size()))];
    const double d = across - ((k + 0.5) * spacing_across + y.offset);
    const double a = d / y.half_width;
    if (std::abs(a) >= 1) continue;
    const double profile = std::pow(std::cos(0.5 * std::numbers::pi * a), spec_.profile_exponent);
    const double ripple =
        spec_.twist_amplitude * y.thickness * profile *
        std::cos(2 * std::numbers::pi * spec_.twists_per_crossing * (along + d * twist_tan_) /
                     spacing_along +
                 y.phase);
    // The tube rises from the ground at its edges to its crest, so heights stay continuous.
    const double crest = Crimp(k, crossing, t - crossing, warp) + y.thickness;
    const double h = floor_height_ + (crest - floor_height_) * profile + ripple;
    if (h > best.height) best = {h, a, k};
  }
  return best;
}

double WovenSurface::Streak(int yarn, double across, double along, bool warp) const {
  // Fibres run along the yarn: fine streaks across it, a slow variation along it.
  const std::uint64_t seed = spec_.seed ^ (warp ? 0x5eedULL : 0xfeedULL);
  const double spacing_along = warp ? spec_.weft_spacing : spec_.warp_spacing;
  const std::int64_t key = Mod(yarn, static_cast<int>(warp ? warps_.size() : wefts_.size()));
  const double fine = ValueNoise(seed, key, 3 * (across + 1), 1 << 20);
  const double slow = ValueNoise(seed + 1, key, along / spacing_along,
                                 warp ? warp_along_period_ : weft_along_period_);
  return spec_.albedo_noise * (1.4 * (fine - 0.5) + 0.6 * (slow - 0.5));
}

double WovenSurface::Height(double u, double v) const {
  double w;
  return SmoothMax(YarnLayer(u, v, true).height, YarnLayer(v, u, false).height, blend_px_, &w);
}

double WovenSurface::Evaluate(double u, double v, cv::Vec3d* albedo) const {
  const Layer warp = YarnLayer(u, v, true), weft = YarnLayer(v, u, false);
  double w_warp;
  const double h = SmoothMax(warp.height, weft.height, blend_px_, &w_warp);
  if (albedo) {
    // The dark ground shows through where the surface is within 0.4 yarn thicknesses of it.
    const double t = std::clamp((h - floor_height_ - 0.25 * blend_px_) / (2 * blend_px_), 0.0, 1.0);
    const double w_yarn = t * t * (3 - 2 * t);
    cv::Vec3d colour(0, 0, 0);
    if (w_warp > 0) {
      const int n = static_cast<int>(spec_.warp_colours.size());
      const Yarn& y = warps_[Mod(warp.yarn, static_cast<int>(warps_.size()))];
      colour += w_warp * (1 + y.dye + Streak(warp.yarn, warp.across, v, true)) *
                cv::Vec3d(spec_.warp_colours[Mod(warp.yarn, n)]);
    }
    if (w_warp < 1) {
      const int n = static_cast<int>(spec_.weft_colours.size());
      const Yarn& y = wefts_[Mod(weft.yarn, static_cast<int>(wefts_.size()))];
      colour += (1 - w_warp) * (1 + y.dye + Streak(weft.yarn, weft.across, u, false)) *
                cv::Vec3d(spec_.weft_colours[Mod(weft.yarn, n)]);
    }
    *albedo = w_yarn * colour + (1 - w_yarn) * floor_albedo_;
  }
  return h;
}

GroundTruth GenerateSurface(const TextileSpec& spec, int width, int height, double rotation_deg,
                            const SurfaceOptions& options) {
  if (width < 1 || height < 1) throw std::invalid_argument("GenerateSurface: empty size");
  if (options.supersampling < 1) throw std::invalid_argument("GenerateSurface: supersampling < 1");
  const WovenSurface surface(spec);
  double c, s;
  CosSin(rotation_deg, &c, &s);
  GroundTruth gt;
  gt.rotation_deg = rotation_deg;
  const int ss = options.supersampling;
  const double e = options.gradient_step;
  // Sub-samples on a grid with a margin wide enough for the PSF, so the blur never sees a border
  // and a quarter turn maps the grid onto itself.
  const int margin =
      options.psf_sigma > 0 ? static_cast<int>(std::ceil(3 * options.psf_sigma)) + 1 : 0;
  const int sub_w = (width + 2 * margin) * ss, sub_h = (height + 2 * margin) * ss;
  const double x0 = -0.5 * width - margin, y0 = 0.5 * height + margin;
  cv::Mat h_sub(sub_h, sub_w, CV_32FC1), p_sub(sub_h, sub_w, CV_32FC1),
      q_sub(sub_h, sub_w, CV_32FC1);
  cv::Mat a_sub(sub_h, sub_w, CV_32FC3);
  // Textile coordinates of image point (x, y): R(-theta) (x, y).
  auto at = [&](double x, double y) { return surface.Height(c * x + s * y, -s * x + c * y); };
  cv::parallel_for_(cv::Range(0, sub_h), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      const double y = y0 - (j + 0.5) / ss;
      for (int i = 0; i < sub_w; ++i) {
        const double x = x0 + (i + 0.5) / ss;
        cv::Vec3d albedo;
        h_sub.at<float>(j, i) =
            static_cast<float>(surface.Evaluate(c * x + s * y, -s * x + c * y, &albedo));
        a_sub.at<cv::Vec3f>(j, i) = cv::Vec3f(albedo);
        p_sub.at<float>(j, i) = static_cast<float>((at(x + e, y) - at(x - e, y)) / (2 * e));
        q_sub.at<float>(j, i) = static_cast<float>((at(x, y + e) - at(x, y - e)) / (2 * e));
      }
    }
  });
  // The camera: a Gaussian PSF, then integration over each pixel's area. Both are linear and
  // shift-invariant, so the filtered p, q stay the exact gradient of the filtered height.
  const cv::Rect crop(margin, margin, width, height);
  auto camera = [&](const cv::Mat& sub) {
    cv::Mat blurred = sub;
    if (options.psf_sigma > 0) {
      const double sigma = options.psf_sigma * ss;
      const int k = 2 * static_cast<int>(std::ceil(3 * sigma)) + 1;
      cv::GaussianBlur(sub, blurred, cv::Size(k, k), sigma, sigma, cv::BORDER_REFLECT);
    }
    cv::Mat pixels;
    cv::resize(blurred, pixels, cv::Size(width + 2 * margin, height + 2 * margin), 0, 0,
               cv::INTER_AREA);
    return pixels(crop).clone();
  };
  gt.height = camera(h_sub);
  gt.p = camera(p_sub);
  gt.q = camera(q_sub);
  gt.albedo = camera(a_sub);
  gt.normal.create(height, width, CV_32FC3);
  for (int r = 0; r < height; ++r)
    for (int col = 0; col < width; ++col) {
      const double p = gt.p.at<float>(r, col), q = gt.q.at<float>(r, col);
      const double norm = std::sqrt(p * p + q * q + 1);
      gt.normal.at<cv::Vec3f>(r, col) = cv::Vec3f(-p / norm, -q / norm, 1 / norm);
    }

  const cv::Size2d repeat = spec.RepeatPixels();
  auto multiple = [](double size, double period) {
    const double k = size / period;
    return std::abs(k - std::round(k)) < 1e-9 && std::round(k) >= 1;
  };
  gt.periodic =
      c == 1 && s == 0 && multiple(width, repeat.width) && multiple(height, repeat.height);
  return gt;
}

}  // namespace textile::synth
