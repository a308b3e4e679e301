#include "indexer/photometric/distributed_reconstruct.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include <fftw3-mpi.h>

#include "indexer/core/fftw_planner.h"
#include "indexer/core/sample_error.h"
#include "indexer/core/timing.h"
#include "indexer/io/diligent_format.h"
#include "indexer/photometric/integration.h"
#include "indexer/photometric/reconstruct_error.h"
#include "indexer/photometric/semi_calibrated.h"

namespace textile::photometric {
namespace {

// Agrees on failure across ranks: if any rank's `cause` is non-empty, every rank throws the
// lowest failing rank's failure and cause.
void AgreeOrThrow(const std::string& id, ReconstructFailure failure, const std::string& cause,
                  MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int mine = cause.empty() ? size : rank, first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return;
  int header[2] = {static_cast<int>(failure), static_cast<int>(cause.size())};
  MPI_Bcast(header, 2, MPI_INT, first, comm);
  std::string text = rank == first ? cause : std::string(header[1], '\0');
  MPI_Bcast(text.data(), header[1], MPI_CHAR, first, comm);
  throw ReconstructError(id, static_cast<ReconstructFailure>(header[0]), text);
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

// IEEE-754 floats as unsigned keys in the same order (negatives reversed below the positives).
uint32_t OrderedKey(float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
}

float FromOrderedKey(uint32_t key) {
  const uint32_t bits = (key & 0x80000000u) ? (key & 0x7fffffffu) : ~key;
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

}  // namespace

void MpiSampleReduction::Sum(std::vector<double>* values) const {
  MPI_Allreduce(MPI_IN_PLACE, values->data(), static_cast<int>(values->size()), MPI_DOUBLE,
                MPI_SUM, comm_);
}

std::vector<float> MpiSampleReduction::Select(std::vector<std::vector<float>>* values,
                                              const std::vector<int64_t>& k) const {
  // Most significant byte first: each round's histogram over every rank names the byte of the
  // wanted key, and only the candidates with that prefix stay for the next round.
  constexpr int kBins = 256;
  const size_t lists = values->size();
  std::vector<std::vector<uint32_t>> keys(lists);
  for (size_t i = 0; i < lists; ++i) {
    keys[i].reserve((*values)[i].size());
    for (float v : (*values)[i]) keys[i].push_back(OrderedKey(v));
  }
  std::vector<uint32_t> prefix(lists, 0);
  std::vector<int64_t> rank = k;  // rank of the wanted value among the remaining candidates
  std::vector<int64_t> histogram(lists * kBins);
  for (int shift = 24; shift >= 0; shift -= 8) {
    std::fill(histogram.begin(), histogram.end(), 0);
    for (size_t i = 0; i < lists; ++i)
      for (uint32_t key : keys[i]) ++histogram[i * kBins + ((key >> shift) & 0xff)];
    MPI_Allreduce(MPI_IN_PLACE, histogram.data(), static_cast<int>(histogram.size()), MPI_INT64_T,
                  MPI_SUM, comm_);
    for (size_t i = 0; i < lists; ++i) {
      const int64_t* h = &histogram[i * kBins];
      int bin = 0;
      for (int64_t below = 0; bin < kBins; ++bin) {
        if (below + h[bin] > rank[i]) {
          rank[i] -= below;
          break;
        }
        below += h[bin];
      }
      CV_Assert(bin < kBins);  // k[i] was below the pooled count
      prefix[i] |= static_cast<uint32_t>(bin) << shift;
      std::erase_if(keys[i], [&](uint32_t key) { return ((key >> shift) & 0xff) != uint32_t(bin); });
    }
  }
  std::vector<float> out(lists);
  for (size_t i = 0; i < lists; ++i) out[i] = FromOrderedKey(prefix[i]);
  return out;
}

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
  MakeFftwPlannerThreadSafe();  // FFTW-MPI plans through the same process-wide planner lock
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
  FrankotChellappaProjection(gx, gr, rows, cols, static_cast<int>(local_0_start),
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
                               const ReconstructOptions& options, MPI_Comm comm,
                               ReconstructReport* report, PhotometricSample* sample_out) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  PhotometricSample sample;
  ReconstructFailure failure = ReconstructFailure::kUnreadable;
  std::string cause;
  try {
    sample = io::ReadPhotometricSample(path, id);
    if (sample.albedo_only) {
      failure = ReconstructFailure::kBadInput;
      cause = "albedo-only sample has no geometry to integrate";
    }
  } catch (const SampleError& e) {
    cause = e.cause();
  }
  AgreeOrThrow(id, failure, cause, comm);

  StageClock clock;
  const Slab slab = LocalSlab(sample.height(), sample.width(), comm);
  // This rank's rows of the sample: a view, no copy.
  PhotometricSample rows = sample;
  const cv::Range range(slab.first_row, slab.first_row + slab.num_rows);
  for (auto& image : rows.images) image = image.rowRange(range);
  rows.mask = sample.mask.rowRange(range);
  // Collective, also on a rank whose slab is empty or masked out; its refusals (lights, no pixel
  // solved in the whole sample) are the same on every rank, so every rank throws or none does.
  const MpiSampleReduction whole(comm);
  PsResult ps = options.estimate_intensities ? SolveSemiCalibrated(rows, options.ps, whole)
                                             : SolvePhotometricStereo(rows, options.ps, whole);
  const double solve_ms = clock.wall_ms(), solve_cpu_ms = clock.cpu_ms();

  clock.Restart();
  cv::Mat p, q, g;
  NormalsToGradients(ps.normal, ps.mask, &p, &q, &g);
  const bool fc = options.integrator == Integrator::kFrankotChellappa;
  cv::Mat height_rows;
  if (fc) height_rows = DistributedFrankotChellappa(p, q, slab, comm);

  ps.normal = GatherRows(ps.normal, slab, CV_32FC3, comm);
  ps.albedo = GatherRows(ps.albedo, slab, CV_32FC3, comm);
  ps.mask = GatherRows(ps.mask, slab, CV_8UC1, comm);
  const cv::Mat height = fc ? GatherRows(height_rows, slab, CV_32FC1, comm) : cv::Mat();
  if (rank != 0) return Surface{};

  Surface surface = BuildSurface(
      id, sample.num_lights(), std::move(ps),
      [&](const cv::Mat& full_p, const cv::Mat& full_q) {
        return fc ? height : SolveHeight(full_p, full_q, options.integrator);
      },
      report);
  if (report) {
    report->solve_ms = solve_ms;
    report->integrate_ms = clock.wall_ms();
    report->solve_cpu_ms = solve_cpu_ms;
    report->integrate_cpu_ms = clock.cpu_ms();
  }
  if (sample_out) *sample_out = std::move(sample);
  return surface;
}

}  // namespace textile::photometric
