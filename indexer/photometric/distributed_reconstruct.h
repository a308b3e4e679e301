#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <mpi.h>
#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"
#include "indexer/core/surface.h"
#include "indexer/photometric/reconstruct.h"
#include "indexer/photometric/sample_reduction.h"

// The slab-parallel reconstruction of one large sample by every rank of an MPI communicator: the
// same surface as Reconstruct (reconstruct.h), which shares its surface-building step.
namespace textile::photometric {

// Row slab of a rows x cols image owned by this rank in FFTW-MPI's slab decomposition of the
// r2c transform (fftw_mpi_local_size_2d over rows x (cols/2 + 1)).
struct Slab {
  int rows = 0, cols = 0;
  int first_row = 0, num_rows = 0;
};
Slab LocalSlab(int rows, int cols, MPI_Comm comm);

// Frankot-Chellappa integration with FFTW-MPI, the same projection as
// SolveHeight(..., kFrankotChellappa) (Frankot & Chellappa 1988; integration.cc) but distributed.
// Collective. p_slab and q_slab are this rank's LocalSlab rows (CV_32FC1, num_rows x cols);
// returns this rank's rows of the height before the zero level (which needs the whole mask and is
// set after gathering).
cv::Mat DistributedFrankotChellappa(const cv::Mat& p_slab, const cv::Mat& q_slab, const Slab& slab,
                                    MPI_Comm comm);

// The SampleReduction of a sample split over the ranks of `comm`: sums by MPI_Allreduce, order
// statistics by an exact radix select over all ranks (four rounds of 256-bin histograms of the
// floats' order-preserving bit patterns, summed by MPI_Allreduce): the value a serial
// std::nth_element over the pooled values gives. Every call is collective.
class MpiSampleReduction : public SampleReduction {
 public:
  explicit MpiSampleReduction(MPI_Comm comm) : comm_(comm) {}
  void Sum(std::vector<double>* values) const override;
  std::vector<float> Select(std::vector<std::vector<float>>* values,
                            const std::vector<int64_t>& k) const override;

 private:
  MPI_Comm comm_;
};

// Full reconstruction of one sample by every rank of comm together: each rank reads the sample
// and solves photometric stereo on its own slab of rows. The solve is per pixel, and what robust
// mode decides over the whole sample (which images are inconsistent) is decided over every slab
// through MpiSampleReduction, so each slab equals those rows of the serial solve. Then
// DistributedFrankotChellappa integrates, the slabs are gathered to rank 0, and rank 0 builds the
// surface with BuildSurface and returns it (other ranks return an empty one).
// Integrator::kDctPoisson is integrated serially on rank 0 after the gather. A bad sample throws
// ReconstructError on every rank (errors are agreed collectively, so no rank is left waiting).
Surface DistributedReconstruct(const std::filesystem::path& path, const std::string& id,
                               const ReconstructOptions& options, MPI_Comm comm,
                               ReconstructReport* report, PhotometricSample* sample_out = nullptr);

}  // namespace textile::photometric
