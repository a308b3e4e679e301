#pragma once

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

  bool is_kernel() const { return !kernel.empty(); }
};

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
