#include "indexer/features/filter_spec.h"

#include <cmath>
#include <limits>

namespace textile::features {

double FrequencyAngleDeg(double u, double v) {
  double deg = std::atan2(v, u) * 180.0 / M_PI;
  if (deg < 0) deg += 360.0;
  if (deg >= 360.0) deg -= 360.0;
  return deg;
}

FilterSpec PolarFilter(std::string name, std::function<double(double r, double angle_deg)> h) {
  FilterSpec spec;
  spec.name = std::move(name);
  spec.response = [h](double u, double v) { return h(std::hypot(u, v), FrequencyAngleDeg(u, v)); };
  spec.polar_response = std::move(h);
  return spec;
}

double AngularDistanceDeg(double a, double b, double period) {
  double d = std::fmod(std::fabs(a - b), period);
  return std::min(d, period - d);
}

cv::Mat NormaliseKernel(const cv::Mat& kernel) {
  cv::Mat f = kernel - cv::mean(kernel)[0];
  const double l1 = cv::norm(f, cv::NORM_L1);
  if (l1 > 0) f /= l1;
  return f;
}

namespace {

// The meshgrid of makeLMfilters: x = -h..h left to right, y = h..-h top to bottom.
template <typename Fn>
cv::Mat Tabulate(int size, Fn fn) {
  const int h = (size - 1) / 2;
  cv::Mat k(size, size, CV_64FC1);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) k.at<double>(r, c) = fn(double(c - h), double(h - r));
  }
  return k;
}

cv::Mat GaussianEnvelope(int size, double sigma) {
  // fspecial: exp(-(x^2 + y^2) / (2 sigma^2)), entries below eps * max set to zero, sum to 1.
  cv::Mat g = Tabulate(
      size, [&](double x, double y) { return std::exp(-(x * x + y * y) / (2 * sigma * sigma)); });
  double max_value = 0;
  cv::minMaxLoc(g, nullptr, &max_value);
  const double eps = std::numeric_limits<double>::epsilon();
  g.setTo(0, g < eps * max_value);
  const double sum = cv::sum(g)[0];
  if (sum != 0) g /= sum;
  return g;
}

// gauss1d of makeLMfilters.
double Gauss1d(double sigma, double x, int order) {
  const double variance = sigma * sigma;
  const double denom = 2 * variance;
  double g = std::exp(-x * x / denom) / std::sqrt(M_PI * denom);
  if (order == 1) g = -g * (x / variance);
  if (order == 2) g = g * ((x * x - variance) / (variance * variance));
  return g;
}

}  // namespace

cv::Mat GaussianKernel(int size, double sigma) { return GaussianEnvelope(size, sigma); }

cv::Mat LogKernel(int size, double sigma) {
  const cv::Mat h = GaussianEnvelope(size, sigma);
  const double s2 = sigma * sigma;
  cv::Mat h1 =
      Tabulate(size, [&](double x, double y) { return (x * x + y * y - 2 * s2) / (s2 * s2); });
  h1 = h1.mul(h);
  return h1 - cv::sum(h1)[0] / double(size * size);  // fspecial: make the filter sum to zero
}

cv::Mat OrientedDerivativeKernel(int size, double scale, int order, double angle_rad) {
  // makeLMfilters uses rotpts = R(angle) * pts, which turns the kernel clockwise as the
  // orientation index grows; we use R(-angle) so that orientation bin k lies at +k * 30 deg
  // counter-clockwise, the same direction as the frequency-defined banks.
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return Tabulate(size, [&](double x, double y) {
    const double rx = c * x + s * y;
    const double ry = -s * x + c * y;
    return Gauss1d(3 * scale, rx, 0) * Gauss1d(scale, ry, order);
  });
}

}  // namespace textile::features
