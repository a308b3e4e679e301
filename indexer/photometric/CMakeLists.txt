textile_add_library(NAME photometric
  SRCS photometric_stereo.cc integration.cc reconstruct.cc normal_error.cc light_subset.cc
       surface_from_path.cc
  DEPS textile::core textile::io textile::fftw
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
