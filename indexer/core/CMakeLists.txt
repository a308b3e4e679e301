textile_add_library(NAME core
  SRCS gnuplot_chart.cc parallel_for.cc progress_reporter.cc fftw_planner.cc surface.cc
  DEPS textile::fftw opencv_core opencv_imgproc opencv_imgcodecs)
