#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace textile::features {

// One linear filter of a bank, defined either in the frequency plane or as a spatial kernel.
// Frequencies are fractions of Nyquist (u along x to the right, v along y up, 1.0 = Nyquist along
// an axis); spatial kernels are odd-sized CV_64FC1 with row 0 at the top (y up, MATLAB meshgrid
// order of Varma's makeLMfilters / makeSfilters / makeRFSfilters) and the centre at the middle.
struct FilterSpec {
  std::string name;
  std::function<double(double u, double v)> response;  // real H(u, v); empty for kernels
  cv::Mat kernel;                                      // empty for frequency-defined filters
  // The same H of the polar frequency, r = hypot(u, v) and FrequencyAngleDeg(u, v), for the banks
  // defined that way (ring, wedge, Gabor): a FilterSet then computes each bin's r and angle once
  // for all of them (they were ~25 % of a filter bank's build). Every frequency-defined filter of
  // a FilterSet has it (PolarFilter); empty for kernels.
  std::function<double(double r, double angle_deg)> polar_response;

  bool is_kernel() const { return !kernel.empty(); }
};

// A frequency-defined filter given in polar form; its `response` goes through hypot and
// FrequencyAngleDeg, so both forms give the same values bit for bit.
FilterSpec PolarFilter(std::string name, std::function<double(double r, double angle_deg)> h);

// std::exp(x), returning its +0 at once where it underflows (x < -746: exp(-745.14) is already
// below half the smallest subnormal). A filter's Gaussian far from its centre has exponents of
// -1e3 to -1e6, and glibc's exp takes a slow path for each (its underflow handling was ~20 % of
// a 512 x 512 filter bank's build, perf); the values are bit for bit std::exp's.
inline double ExpFlushingUnderflow(double x) { return x < -746 ? 0.0 : std::exp(x); }

// Frequency-plane angle of (u, v) in degrees in [0, 360), counter-clockwise from +u.
double FrequencyAngleDeg(double u, double v);

// Smallest absolute difference of two angles modulo `period` degrees.
double AngularDistanceDeg(double a, double b, double period);

// Varma's normalise(): zero mean, unit L1 norm (makeLMfilters, makeSfilters, makeRFSfilters).
cv::Mat NormaliseKernel(const cv::Mat& kernel);

// MATLAB fspecial('gaussian', size, sigma) and fspecial('log', size, sigma), CV_64FC1.
cv::Mat GaussianKernel(int size, double sigma);
cv::Mat LogKernel(int size, double sigma);

// Varma's makefilter(scale, 0, order, rotpts, sup) of makeLMfilters / makeRFSfilters: a Gaussian
// elongated 3:1 (sigma 3 * scale along the filter's x, scale along its y) differentiated `order`
// (1 edge, 2 bar) times along its y, rotated counter-clockwise by angle_rad. Not normalised.
cv::Mat OrientedDerivativeKernel(int size, double scale, int order, double angle_rad);

}  // namespace textile::features
