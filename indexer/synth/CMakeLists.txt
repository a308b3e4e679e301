textile_add_library(NAME synth
  SRCS weave_pattern.cc textile_spec.cc heightfield.cc lights.cc capture_renderer.cc
       sample_writer.cc catalogue_writer.cc
  DEPS textile::core opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)

textile_add_executable(NAME textile-synth SRCS textile_synth_main.cc DEPS textile::synth CLI11::CLI11)
textile_add_benchmark(NAME synth_benchmark SRCS synth_benchmark.cc DEPS textile::synth)
