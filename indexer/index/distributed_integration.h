#pragma once

#include <string>

#include <mpi.h>
#include <opencv2/core.hpp>

#include "indexer/core/photometric_sample.h"
#include "indexer/core/surface.h"
#include "indexer/photometric/reconstruct.h"

namespace textile::index {

// Row slab of a rows x cols image owned by this rank in FFTW-MPI's slab decomposition of the
// r2c transform (fftw_mpi_local_size_2d over rows x (cols/2 + 1)).
struct Slab {
  int rows = 0, cols = 0;
  int first_row = 0, num_rows = 0;
};
Slab LocalSlab(int rows, int cols, MPI_Comm comm);

// Frankot-Chellappa integration with FFTW-MPI, the same projection as
// textile::photometric::IntegrateGradients(..., kFrankotChellappa) (Frankot & Chellappa 1988;
// indexer/photometric/integration.cc) but distributed. Collective. p_slab and q_slab are this
// rank's LocalSlab rows (CV_32FC1, num_rows x cols); returns this rank's rows of the height before
// the masked-mean shift (which needs the whole mask and is applied after gathering).
cv::Mat DistributedFrankotChellappa(const cv::Mat& p_slab, const cv::Mat& q_slab, const Slab& slab,
                                    MPI_Comm comm);

// Full reconstruction of one large sample by every rank of comm together: each rank reads the
// sample, solves photometric stereo on its own slab of rows (the solve is per pixel, so a slab's
// result equals those rows of the whole solve), integrates with DistributedFrankotChellappa, and
// the slabs are gathered to rank 0, which returns the surface (other ranks return an empty one).
// Integrator::kDctPoisson is integrated serially on rank 0 after the gather. A bad sample throws
// SampleError on every rank (errors are agreed collectively, so no rank is left waiting).
Surface DistributedReconstruct(const std::filesystem::path& path, const std::string& id,
                               const photometric::ReconstructOptions& options, MPI_Comm comm,
                               photometric::ReconstructReport* report,
                               PhotometricSample* sample_out = nullptr);

}  // namespace textile::index
