textile_add_library(NAME core
  SRCS gnuplot_chart.cc progress_reporter.cc fftw_planner.cc surface.cc
  DEPS textile::fftw opencv_core opencv_imgproc opencv_imgcodecs)
