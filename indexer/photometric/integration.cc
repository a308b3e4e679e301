#include "indexer/photometric/integration.h"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <vector>

#include <fftw3.h>

#include "indexer/core/fftw_planner.h"

namespace textile::photometric {
namespace {

// Frankot & Chellappa 1988: project (p, q) onto the integrable fields in the Fourier basis,
// H = -j (w_x P + w_r G_r) / (w_x^2 + w_r^2), with G_r = dh/drow = -q (y up). Periodic boundary.
cv::Mat FrankotChellappa(const cv::Mat& p, const cv::Mat& q) {
  const int rows = p.rows, cols = p.cols, half = cols / 2 + 1;
  std::vector<double> in(static_cast<size_t>(rows) * cols);
  fftw_complex* gx = fftw_alloc_complex(static_cast<size_t>(rows) * half);
  fftw_complex* gr = fftw_alloc_complex(static_cast<size_t>(rows) * half);
  fftw_plan forward_x, forward_r, backward;
  {
    MakeFftwPlannerThreadSafe();  // one planner lock for the process; execution needs none
    forward_x = fftw_plan_dft_r2c_2d(rows, cols, in.data(), gx, FFTW_ESTIMATE);
    forward_r = fftw_plan_dft_r2c_2d(rows, cols, in.data(), gr, FFTW_ESTIMATE);
    backward = fftw_plan_dft_c2r_2d(rows, cols, gx, in.data(), FFTW_ESTIMATE);
  }
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) in[static_cast<size_t>(y) * cols + x] = p.at<float>(y, x);
  fftw_execute(forward_x);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) in[static_cast<size_t>(y) * cols + x] = -q.at<float>(y, x);
  fftw_execute(forward_r);

  FrankotChellappaProjection(gx, gr, rows, cols, 0, rows);
  fftw_execute(backward);
  cv::Mat height(rows, cols, CV_32FC1);
  const double norm = 1.0 / (static_cast<double>(rows) * cols);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      height.at<float>(y, x) = static_cast<float>(in[static_cast<size_t>(y) * cols + x] * norm);
  fftw_destroy_plan(forward_x);  // under FFTW's planner lock, as the planning
  fftw_destroy_plan(forward_r);
  fftw_destroy_plan(backward);
  fftw_free(gx);
  fftw_free(gr);
  return height;
}

// Least-squares integration with Neumann boundary (Simchony, Chellappa & Shao 1990): minimise
// sum (h[j+1] - h[j] - g[j+1/2])^2 over both axes, g at half-pixels by averaging neighbours.
// The normal equations D^T D h = D^T g have the Neumann Laplacian, diagonal in the DCT-II basis
// with eigenvalues (2 - 2 cos(pi k / W)) + (2 - 2 cos(pi l / H)).
cv::Mat DctPoisson(const cv::Mat& p, const cv::Mat& q) {
  const int rows = p.rows, cols = p.cols;
  std::vector<double> rhs(static_cast<size_t>(rows) * cols, 0.0);
  auto at = [&](int y, int x) -> double& { return rhs[static_cast<size_t>(y) * cols + x]; };
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x + 1 < cols; ++x) {
      const double g = 0.5 * (p.at<float>(y, x) + p.at<float>(y, x + 1));
      at(y, x) -= g;
      at(y, x + 1) += g;
    }
  for (int y = 0; y + 1 < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const double g = -0.5 * (q.at<float>(y, x) + q.at<float>(y + 1, x));  // dh/drow
      at(y, x) -= g;
      at(y + 1, x) += g;
    }
  std::vector<double> spectrum(rhs.size());
  fftw_plan forward, backward;
  {
    MakeFftwPlannerThreadSafe();  // one planner lock for the process; execution needs none
    forward = fftw_plan_r2r_2d(rows, cols, rhs.data(), spectrum.data(), FFTW_REDFT10, FFTW_REDFT10,
                               FFTW_ESTIMATE);
    backward = fftw_plan_r2r_2d(rows, cols, spectrum.data(), rhs.data(), FFTW_REDFT01, FFTW_REDFT01,
                                FFTW_ESTIMATE);
  }
  fftw_execute(forward);
  for (int l = 0; l < rows; ++l) {
    const double ey = 2 - 2 * std::cos(M_PI * l / rows);
    for (int k = 0; k < cols; ++k) {
      const double e = ey + 2 - 2 * std::cos(M_PI * k / cols);
      double& s = spectrum[static_cast<size_t>(l) * cols + k];
      s = e > 0 ? s / e : 0.0;
    }
  }
  fftw_execute(backward);
  fftw_destroy_plan(forward);  // under FFTW's planner lock, as the planning
  fftw_destroy_plan(backward);
  cv::Mat height(rows, cols, CV_32FC1);
  const double norm = 1.0 / (4.0 * rows * cols);  // REDFT10 then REDFT01 scales by 2W * 2H
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      height.at<float>(y, x) = static_cast<float>(rhs[static_cast<size_t>(y) * cols + x] * norm);
  return height;
}

}  // namespace

void FrankotChellappaProjection(double (*gx)[2], const double (*gr)[2], int rows, int cols,
                                int first_row, int count) {
  const int half = cols / 2 + 1;
  for (int i = 0; i < count; ++i) {
    const int v = first_row + i;
    const double wr = 2 * M_PI * (v <= rows / 2 ? v : v - rows) / rows;
    for (int u = 0; u < half; ++u) {
      const double wx = 2 * M_PI * u / cols;
      const size_t k = static_cast<size_t>(i) * half + u;
      const double denom = wx * wx + wr * wr;
      if (denom == 0) {
        gx[k][0] = gx[k][1] = 0;
        continue;
      }
      const double re = wx * gx[k][0] + wr * gr[k][0];
      const double im = wx * gx[k][1] + wr * gr[k][1];
      gx[k][0] = im / denom;
      gx[k][1] = -re / denom;
    }
  }
}

Integrator ParseIntegrator(const std::string& name) { return kIntegratorNames.Parse(name); }

std::string ToString(Integrator integrator) { return std::string(kIntegratorNames.Name(integrator)); }

cv::Mat SolveHeight(const cv::Mat& p, const cv::Mat& q, Integrator integrator) {
  CV_Assert(p.type() == CV_32FC1 && q.type() == CV_32FC1 && p.size() == q.size());
  return integrator == Integrator::kFrankotChellappa ? FrankotChellappa(p, q) : DctPoisson(p, q);
}

void SetZeroLevel(cv::Mat* height, const cv::Mat& mask) {
  const double mean = cv::mean(*height, mask.empty() ? cv::noArray() : mask)[0];
  *height -= mean;
  if (!mask.empty()) height->setTo(0, mask == 0);
}

cv::Mat IntegrateGradients(const cv::Mat& p, const cv::Mat& q, const cv::Mat& mask,
                           Integrator integrator) {
  cv::Mat height = SolveHeight(p, q, integrator);
  SetZeroLevel(&height, mask);
  return height;
}

}  // namespace textile::photometric
