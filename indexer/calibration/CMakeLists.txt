textile_add_library(NAME calibration
  SRCS calibration_capture.cc sphere.cc highlight.cc light_calibration.cc calibration_output.cc
  DEPS textile::core textile::io textile::photometric opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
