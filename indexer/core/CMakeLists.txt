textile_add_library(NAME core
  SRCS line_chart.cc surface.cc
  DEPS opencv_core opencv_imgproc opencv_imgcodecs)
