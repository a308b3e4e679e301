foreach(module core io photometric calibration synth features store index serving tools)
  add_subdirectory(${module})
endforeach()
