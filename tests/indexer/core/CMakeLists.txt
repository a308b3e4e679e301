foreach(name enum_names progress_reporter fftw_planner parse_number parallel_for check_option)
  textile_add_test(NAME core_${name}_test SRCS ${name}_test.cc DEPS textile::core)
endforeach()
textile_add_test(NAME core_gnuplot_chart_test SRCS gnuplot_chart_test.cc
  DEPS textile::core textile::testing opencv_imgcodecs)
