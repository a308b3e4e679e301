foreach(module core io photometric synth features store index serving tools)
  add_subdirectory(${module})
endforeach()
