foreach(module core io photometric synth features store index tools)
  add_subdirectory(${module})
endforeach()
