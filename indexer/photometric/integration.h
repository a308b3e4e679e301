#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace textile::photometric {

enum class Integrator {
  kFrankotChellappa,  // FFT projection onto integrable surfaces; periodic boundary (thesis §4.1)
  kDctPoisson,        // Poisson equation with Neumann boundary by DCT (Simchony et al. 1990)
};

Integrator ParseIntegrator(const std::string& name);  // "fc" | "dct"
std::string ToString(Integrator integrator);

// Integrates the gradient field (p = dh/dx with x right, q = dh/dy with y up; arrays in image row
// order) into a heightmap in pixel units. Zero level: the mean height over the mask is 0.
cv::Mat IntegrateGradients(const cv::Mat& p, const cv::Mat& q, const cv::Mat& mask,
                           Integrator integrator);

}  // namespace textile::photometric
