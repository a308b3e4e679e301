// Run under mpirun by distributed_reconstruct_test.
//   distributed_reconstruct_check SAMPLE_DIR fc|dct ls|robust [estimate]
//     reconstructs one sample with DistributedReconstruct on all ranks and, on rank 0, with the
//     serial Reconstruct, and prints the largest differences as one JSON line; `estimate` sets
//     estimate_intensities and adds the largest difference of the estimated intensities.
//   distributed_reconstruct_check --select
//     MpiSampleReduction::Select on values spread unevenly over the ranks against std::nth_element
//     of the pooled values on rank 0; prints {"ranks": N, "selects": S, "mismatches": M}.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <fftw3-mpi.h>
#include <mpi.h>
#include <opencv2/core.hpp>

#include "indexer/io/diligent_format.h"
#include "indexer/photometric/distributed_reconstruct.h"
#include "indexer/photometric/reconstruct_error.h"

namespace {
using namespace textile;

std::string Json(const std::vector<int>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + std::to_string(v[i]);
  return out + "]";
}

// The largest element-wise difference of two intensity lists (infinite when the sizes differ).
double MaxDiff(const std::vector<cv::Vec3d>& a, const std::vector<cv::Vec3d>& b) {
  if (a.size() != b.size()) return INFINITY;
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, cv::norm(a[i] - b[i], cv::NORM_INF));
  return d;
}

int CheckReconstruct(const char* dir, const char* integrator, const char* method, bool estimate,
                     int rank, int size) {
  photometric::ReconstructOptions options;
  options.estimate_intensities = estimate;
  options.integrator = photometric::ParseIntegrator(integrator);
  options.ps.method = photometric::ParsePsMethod(method);
  photometric::ReconstructReport dist_report, serial_report;
  try {
    const Surface dist = photometric::DistributedReconstruct(dir, "check", options, MPI_COMM_WORLD,
                                                             &dist_report);
    if (rank == 0) {
      const auto sample = io::ReadPhotometricSample(dir, "check");
      const Surface serial = photometric::Reconstruct(sample, options, &serial_report);
      double lo, hi;
      cv::minMaxLoc(serial.height, &lo, &hi);
      std::printf(
          "{\"ranks\": %d, \"max_height_diff\": %.3e, \"height_range\": %.6f, "
          "\"max_normal_diff\": %.3e, \"max_albedo_diff\": %.3e, \"max_p_diff\": %.3e, "
          "\"max_q_diff\": %.3e, \"max_gradient_diff\": %.3e, \"mask_diff\": %d, "
          "\"pixels\": [%d, %d], \"rms\": [%.9f, %.9f], \"rejected\": [%.9f, %.9f], "
          "\"condition\": [%.9f, %.9f], \"dropped\": [%s, %s], \"estimated\": [%zu, %zu], "
          "\"max_intensity_diff\": %.3e}\n",
          size, cv::norm(dist.height, serial.height, cv::NORM_INF), hi - lo,
          cv::norm(dist.normal, serial.normal, cv::NORM_INF),
          cv::norm(dist.albedo, serial.albedo, cv::NORM_INF),
          cv::norm(dist.p, serial.p, cv::NORM_INF), cv::norm(dist.q, serial.q, cv::NORM_INF),
          cv::norm(dist.gradient, serial.gradient, cv::NORM_INF),
          cv::countNonZero(dist.mask != serial.mask), dist_report.pixels, serial_report.pixels,
          dist_report.rms_residual, serial_report.rms_residual, dist_report.rejected_fraction,
          serial_report.rejected_fraction, dist_report.condition_number,
          serial_report.condition_number, Json(dist_report.dropped_images).c_str(),
          Json(serial_report.dropped_images).c_str(), dist_report.estimated_intensities.size(),
          serial_report.estimated_intensities.size(),
          MaxDiff(dist_report.estimated_intensities, serial_report.estimated_intensities));
    }
  } catch (const photometric::ReconstructError& e) {
    if (rank == 0)
      std::printf("{\"error\": \"%s\", \"failure\": %d}\n", e.what(), static_cast<int>(e.failure()));
    return 3;
  }
  return 0;
}

// Lists of several shapes (empty on some ranks, ties, negatives, +-0, one value in all) and
// every rank from 0 to count - 1 of a few of them.
int CheckSelect(int rank, int size) {
  std::mt19937 rng(1234 + rank);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::vector<std::vector<float>> mine(5);
  for (int i = 0; i < 200 + 37 * rank; ++i) mine[0].push_back(gauss(rng));
  if (rank % 2 == 0)
    for (int i = 0; i < 50; ++i) mine[1].push_back(std::round(4 * gauss(rng)) / 4);  // ties
  mine[2] = {rank == 0 ? 1.f : -0.f, 0.f, -1e-30f, 3e38f, -3e38f};
  if (rank == size - 1) mine[3] = {0.5f};
  for (int i = 0; i < 20; ++i) mine[4].push_back(-std::abs(gauss(rng)) * 1e-3f);
  // The pooled lists on rank 0, in rank order.
  std::vector<std::vector<float>> pooled(mine.size());
  std::vector<int64_t> counts(mine.size());
  for (size_t i = 0; i < mine.size(); ++i) {
    int n = static_cast<int>(mine[i].size());
    std::vector<int> sizes(size), displs(size);
    MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < size; ++r) displs[r] = total, total += sizes[r];
    MPI_Bcast(&total, 1, MPI_INT, 0, MPI_COMM_WORLD);
    counts[i] = total;
    pooled[i].resize(total);
    MPI_Gatherv(mine[i].data(), n, MPI_FLOAT, pooled[i].data(), sizes.data(), displs.data(),
                MPI_FLOAT, 0, MPI_COMM_WORLD);
  }
  const photometric::MpiSampleReduction whole(MPI_COMM_WORLD);
  int selects = 0, mismatches = 0;
  for (int64_t k = 0; k < counts[2]; ++k) {  // every rank of the extreme-value list
    std::vector<std::vector<float>> lists = mine;
    const std::vector<int64_t> ks = {k * counts[0] / counts[2], k % counts[1], k, 0,
                                     counts[4] - 1 - k % counts[4]};
    const std::vector<float> got = whole.Select(&lists, ks);
    if (rank != 0) continue;
    for (size_t i = 0; i < ks.size(); ++i) {
      std::vector<float> v = pooled[i];
      std::nth_element(v.begin(), v.begin() + ks[i], v.end());
      ++selects;
      if (!(got[i] == v[ks[i]])) {
        ++mismatches;
        std::fprintf(stderr, "list %zu k %lld: select %.9g, nth_element %.9g\n", i,
                     static_cast<long long>(ks[i]), got[i], v[ks[i]]);
      }
    }
  }
  if (rank == 0)
    std::printf("{\"ranks\": %d, \"selects\": %d, \"mismatches\": %d}\n", size, selects, mismatches);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  fftw_mpi_init();
  cv::setNumThreads(1);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int code = 2;
  if (argc == 2 && std::string(argv[1]) == "--select")
    code = CheckSelect(rank, size);
  else if (argc == 4 || (argc == 5 && std::string(argv[4]) == "estimate"))
    code = CheckReconstruct(argv[1], argv[2], argv[3], argc == 5, rank, size);
  else if (rank == 0)
    std::fprintf(stderr, "usage: %s SAMPLE_DIR fc|dct ls|robust [estimate] | --select\n", argv[0]);
  fftw_mpi_cleanup();
  MPI_Finalize();
  return code;
}
