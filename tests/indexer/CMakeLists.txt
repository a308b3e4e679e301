foreach(module core io photometric synth features store index)
  add_subdirectory(${module})
endforeach()
