textile_add_library(NAME photometric
  SRCS photometric_stereo.cc integration.cc reconstruct.cc surface_writer.cc normal_error.cc light_subset.cc
  DEPS textile::core textile::fftw
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

textile_add_executable(NAME textile-reconstruct SRCS reconstruct_main.cc
  DEPS textile::photometric CLI11::CLI11 nlohmann_json::nlohmann_json)

textile_add_benchmark(NAME photometric_benchmark SRCS photometric_benchmark.cc
  DEPS textile::photometric)

textile_add_executable(NAME textile-light-study SRCS light_study_main.cc
  DEPS textile::photometric CLI11::CLI11)
