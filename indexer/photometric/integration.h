#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "indexer/core/enum_names.h"

namespace textile::photometric {

enum class Integrator {
  kFrankotChellappa,  // FFT projection onto integrable surfaces; periodic boundary (thesis §4.1)
  kDctPoisson,        // Poisson equation with Neumann boundary by DCT (Simchony et al. 1990)
};

inline constexpr auto kIntegratorNames = MakeEnumNames<Integrator>(
    "integrator", {{Integrator::kFrankotChellappa, "fc"}, {Integrator::kDctPoisson, "dct"}});
Integrator ParseIntegrator(const std::string& name);  // kIntegratorNames; throws
std::string ToString(Integrator integrator);

// Integrates the gradient field (p = dh/dx with x right, q = dh/dy with y up; arrays in image row
// order) into a heightmap in pixel units. Zero level: the mean height over the mask is 0.
cv::Mat IntegrateGradients(const cv::Mat& p, const cv::Mat& q, const cv::Mat& mask,
                           Integrator integrator);

// The two steps of IntegrateGradients: the height up to an additive constant, then the zero level
// (mean over the mask 0, and 0 outside; the whole image when the mask is empty).
cv::Mat SolveHeight(const cv::Mat& p, const cv::Mat& q, Integrator integrator);
void SetZeroLevel(cv::Mat* height, const cv::Mat& mask);

// The Frankot-Chellappa projection in the Fourier domain, on `count` rows starting at spectrum
// row `first_row` of the r2c half spectra (cols / 2 + 1 complex values per row) of a rows x cols
// image: gx <- -j (w_x Gx + w_r Gr) / (w_x^2 + w_r^2), 0 at DC, where gx holds FFT(dh/dx) and gr
// FFT(dh/drow). Shared by the serial integrator and the FFTW-MPI slab integrator (same rows).
void FrankotChellappaProjection(double (*gx)[2], const double (*gr)[2], int rows, int cols,
                                int first_row, int count);

}  // namespace textile::photometric
