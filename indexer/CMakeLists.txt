# Modules in dependency order; each module's folder owns its library, tools and benchmarks.
foreach(module core photometric synth features store index)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
