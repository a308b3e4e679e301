foreach(module io photometric synth features store index)
  add_subdirectory(${module})
endforeach()
