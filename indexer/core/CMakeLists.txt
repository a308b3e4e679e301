textile_add_library(NAME core
  SRCS npy.cc photometric_sample.cc photometric_sample_writer.cc gpu_maps.cc line_chart.cc catalogue.cc
  DEPS opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
