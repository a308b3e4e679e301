#include "indexer/index/distributed_integration.h"
#include "indexer/core/timing.h"
#include "indexer/photometric/integration.h"

#include <chrono>
#include <cmath>
#include <vector>

#include <fftw3-mpi.h>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"

namespace textile::index {
namespace {


// Agrees on failure across ranks: if any rank's `cause` is non-empty, every rank throws the
// lowest failing rank's cause.
void AgreeOrThrow(const std::string& id, const std::string& cause, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int mine = cause.empty() ? size : rank, first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return;
  int length = rank == first ? static_cast<int>(cause.size()) : 0;
  MPI_Bcast(&length, 1, MPI_INT, first, comm);
  std::string text = rank == first ? cause : std::string(length, '\0');
  MPI_Bcast(text.data(), length, MPI_CHAR, first, comm);
  throw SampleError(id, text);
}

// Gathers every rank's slab rows (same type, cols columns) into a full image on rank 0.
cv::Mat GatherRows(const cv::Mat& slab_rows, const Slab& slab, int type, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int row_bytes = static_cast<int>(slab.cols * CV_ELEM_SIZE(type));
  std::vector<int> counts(size), displs(size);
  const int mine = slab.num_rows * row_bytes;
  MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  cv::Mat full;
  if (rank == 0) {
    full.create(slab.rows, slab.cols, type);
    for (int r = 0, offset = 0; r < size; ++r) displs[r] = offset, offset += counts[r];
  }
  const cv::Mat dense = slab_rows.isContinuous() ? slab_rows : slab_rows.clone();
  MPI_Gatherv(slab.num_rows > 0 ? dense.data : nullptr, mine, MPI_BYTE,
              rank == 0 ? full.data : nullptr, counts.data(), displs.data(), MPI_BYTE, 0, comm);
  return full;
}

}  // namespace

Slab LocalSlab(int rows, int cols, MPI_Comm comm) {
  ptrdiff_t local_n0 = 0, local_0_start = 0;
  fftw_mpi_local_size_2d(rows, cols / 2 + 1, comm, &local_n0, &local_0_start);
  return Slab{rows, cols, static_cast<int>(local_0_start), static_cast<int>(local_n0)};
}

cv::Mat DistributedFrankotChellappa(const cv::Mat& p_slab, const cv::Mat& q_slab, const Slab& slab,
                                    MPI_Comm comm) {
  const int rows = slab.rows, cols = slab.cols, half = cols / 2 + 1;
  ptrdiff_t local_n0 = 0, local_0_start = 0;
  const ptrdiff_t alloc = fftw_mpi_local_size_2d(rows, half, comm, &local_n0, &local_0_start);
  // FFTW-MPI r2c: the real array is padded to 2 * half per row (FFTW manual §6.5).
  double* in = fftw_alloc_real(2 * alloc);
  fftw_complex* gx = fftw_alloc_complex(alloc);
  fftw_complex* gr = fftw_alloc_complex(alloc);
  fftw_plan forward_x = fftw_mpi_plan_dft_r2c_2d(rows, cols, in, gx, comm, FFTW_ESTIMATE);
  fftw_plan forward_r = fftw_mpi_plan_dft_r2c_2d(rows, cols, in, gr, comm, FFTW_ESTIMATE);
  fftw_plan backward = fftw_mpi_plan_dft_c2r_2d(rows, cols, gx, in, comm, FFTW_ESTIMATE);
  const size_t stride = 2 * static_cast<size_t>(half);
  for (int y = 0; y < local_n0; ++y)
    for (int x = 0; x < cols; ++x) in[y * stride + x] = p_slab.at<float>(y, x);
  fftw_execute(forward_x);
  for (int y = 0; y < local_n0; ++y)
    for (int x = 0; x < cols; ++x) in[y * stride + x] = -q_slab.at<float>(y, x);  // dh/drow
  fftw_execute(forward_r);
  photometric::FrankotChellappaProjection(gx, gr, rows, cols, static_cast<int>(local_0_start),
                                          static_cast<int>(local_n0));
  fftw_execute(backward);
  cv::Mat height(static_cast<int>(local_n0), cols, CV_32FC1);
  const double norm = 1.0 / (static_cast<double>(rows) * cols);
  for (int y = 0; y < local_n0; ++y)
    for (int x = 0; x < cols; ++x)
      height.at<float>(y, x) = static_cast<float>(in[y * stride + x] * norm);
  fftw_destroy_plan(forward_x);
  fftw_destroy_plan(forward_r);
  fftw_destroy_plan(backward);
  fftw_free(in);
  fftw_free(gx);
  fftw_free(gr);
  return height;
}

Surface DistributedReconstruct(const std::filesystem::path& path, const std::string& id,
                               const photometric::ReconstructOptions& options, MPI_Comm comm,
                               photometric::ReconstructReport* report,
                               PhotometricSample* sample_out) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  PhotometricSample sample;
  std::string cause;
  try {
    sample = io::ReadPhotometricSample(path, id);
    if (sample.albedo_only) cause = "albedo-only sample has no geometry to integrate";
  } catch (const SampleError& e) {
    cause = e.cause();
  }
  AgreeOrThrow(id, cause, comm);

  auto start = SteadyClock::now();
  const Slab slab = LocalSlab(sample.height(), sample.width(), comm);
  // This rank's rows of the sample: a view, no copy.
  PhotometricSample rows = sample;
  const cv::Range range(slab.first_row, slab.first_row + slab.num_rows);
  for (auto& image : rows.images) image = image.rowRange(range);
  rows.mask = sample.mask.rowRange(range);
  photometric::PsResult ps;
  double stats[3] = {0, 0, 0};  // pixels, used observations, squared residual sum
  if (slab.num_rows > 0 && cv::countNonZero(rows.mask) > 0) {
    try {
      ps = photometric::SolvePhotometricStereo(rows, options.ps);
      const double used = (1.0 - ps.rejected_fraction) * ps.pixels * sample.num_lights();
      stats[0] = ps.pixels;
      stats[1] = used;
      stats[2] = ps.rms_residual * ps.rms_residual * used;
    } catch (const SampleError& e) {
      // A slab where no pixel solves is not an error of the sample; the total below decides.
      if (e.cause().find("no pixel could be solved") == std::string::npos) cause = e.cause();
    }
  }
  AgreeOrThrow(id, cause, comm);
  if (ps.normal.empty()) {
    ps.normal = cv::Mat::zeros(slab.num_rows, slab.cols, CV_32FC3);
    ps.albedo = cv::Mat::zeros(slab.num_rows, slab.cols, CV_32FC3);
    ps.mask = cv::Mat::zeros(slab.num_rows, slab.cols, CV_8UC1);
  }
  double totals[3] = {0, 0, 0};
  MPI_Reduce(stats, totals, 3, MPI_DOUBLE, MPI_SUM, 0, comm);
  int any_pixels = 0, mine = stats[0] > 0;
  MPI_Allreduce(&mine, &any_pixels, 1, MPI_INT, MPI_MAX, comm);
  if (!any_pixels)
    throw SampleError(id, "no pixel could be solved (all observations dark or inconsistent)");
  const double solve_ms = MsSince(start);

  start = SteadyClock::now();
  cv::Mat p, q, g;
  NormalsToGradients(ps.normal, ps.mask, &p, &q, &g);
  cv::Mat height_rows;
  const bool fc = options.integrator == photometric::Integrator::kFrankotChellappa;
  if (fc) height_rows = DistributedFrankotChellappa(p, q, slab, comm);

  Surface surface;
  surface.id = id;
  surface.normal = GatherRows(ps.normal, slab, CV_32FC3, comm);
  surface.albedo = GatherRows(ps.albedo, slab, CV_32FC3, comm);
  surface.mask = GatherRows(ps.mask, slab, CV_8UC1, comm);
  cv::Mat height = fc ? GatherRows(height_rows, slab, CV_32FC1, comm) : cv::Mat();
  if (rank != 0) return Surface{};

  NormalsToGradients(surface.normal, surface.mask, &surface.p, &surface.q,
                                  &surface.gradient);
  if (fc) {
    // The masked-mean shift of IntegrateGradients (integration.cc, SubtractMaskedMean).
    const double mean = cv::mean(height, surface.mask)[0];
    height -= mean;
    height.setTo(0, surface.mask == 0);
    surface.height = height;
  } else {
    surface.height = photometric::IntegrateGradients(surface.p, surface.q, surface.mask,
                                                     options.integrator);
  }
  surface.has_geometry = true;
  if (report) {
    report->pixels = static_cast<int>(totals[0]);
    report->lights = sample.num_lights();
    report->condition_number = photometric::LightConditionNumber(sample.light_directions);
    report->rms_residual = totals[1] > 0 ? std::sqrt(totals[2] / totals[1]) : 0;
    report->rejected_fraction =
        totals[0] > 0 ? 1.0 - totals[1] / (totals[0] * sample.num_lights()) : 0;
    report->solve_ms = solve_ms;
    report->integrate_ms = MsSince(start);
  }
  if (sample_out) *sample_out = std::move(sample);
  return surface;
}

}  // namespace textile::index
