// Run under mpirun by distributed_integration_test: reconstructs one sample with
// DistributedReconstruct on all ranks and, on rank 0, with the serial photometric::Reconstruct,
// and prints the largest differences as JSON.
//   distributed_integration_check SAMPLE_DIR fc|dct
#include <cstdio>
#include <string>

#include <fftw3-mpi.h>
#include <mpi.h>
#include <opencv2/core.hpp>

#include "indexer/index/distributed_integration.h"
#include "indexer/io/diligent_format.h"

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  fftw_mpi_init();
  cv::setNumThreads(1);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  textile::photometric::ReconstructOptions options;
  options.integrator = textile::photometric::ParseIntegrator(argc > 2 ? argv[2] : "fc");
  textile::photometric::ReconstructReport dist_report, serial_report;
  int code = 0;
  try {
    const textile::Surface dist = textile::index::DistributedReconstruct(
        argv[1], "check", options, MPI_COMM_WORLD, &dist_report);
    if (rank == 0) {
      const auto sample = textile::io::ReadPhotometricSample(argv[1], "check");
      const textile::Surface serial = textile::photometric::Reconstruct(sample, options, &serial_report);
      double lo, hi;
      cv::minMaxLoc(serial.height, &lo, &hi);
      std::printf(
          "{\"ranks\": %d, \"max_height_diff\": %.3e, \"height_range\": %.6f, "
          "\"max_normal_diff\": %.3e, \"max_albedo_diff\": %.3e, \"max_gradient_diff\": %.3e, "
          "\"mask_diff\": %d, \"pixels\": [%d, %d], \"rms\": [%.9f, %.9f], \"rejected\": [%.9f, %.9f]}\n",
          size, cv::norm(dist.height, serial.height, cv::NORM_INF), hi - lo,
          cv::norm(dist.normal, serial.normal, cv::NORM_INF),
          cv::norm(dist.albedo, serial.albedo, cv::NORM_INF),
          cv::norm(dist.gradient, serial.gradient, cv::NORM_INF),
          cv::countNonZero(dist.mask != serial.mask), dist_report.pixels, serial_report.pixels,
          dist_report.rms_residual, serial_report.rms_residual, dist_report.rejected_fraction,
          serial_report.rejected_fraction);
    }
  } catch (const std::exception& e) {
    if (rank == 0) std::printf("{\"error\": \"%s\"}\n", e.what());
    code = 3;
  }
  fftw_mpi_cleanup();
  MPI_Finalize();
  return code;
}
