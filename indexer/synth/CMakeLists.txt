textile_add_library(NAME synth
  SRCS weave_pattern.cc textile_spec.cc heightfield.cc lights.cc capture_renderer.cc
       sample_writer.cc catalogue_writer.cc calibration_renderer.cc
  DEPS textile::core textile::io opencv_core opencv_imgproc opencv_imgcodecs
       nlohmann_json::nlohmann_json)
