textile_add_library(NAME photometric
  SRCS photometric_stereo.cc sample_reduction.cc integration.cc reconstruct.cc
       distributed_reconstruct.cc normal_error.cc light_subset.cc surface_from_path.cc
       semi_calibrated.cc
  DEPS textile::core textile::io textile::fftw textile::fftw_mpi MPI::MPI_CXX
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
