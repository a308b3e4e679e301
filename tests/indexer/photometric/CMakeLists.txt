textile_add_test(NAME photometric_stereo_test SRCS photometric_stereo_test.cc DEPS textile::photometric textile::io textile::testing)
textile_add_test(NAME integration_test SRCS integration_test.cc DEPS textile::photometric textile::io textile::testing)
textile_add_test(NAME diligent_test SRCS diligent_test.cc DEPS textile::photometric textile::io textile::testing)
textile_add_test(NAME synthetic_textile_test SRCS synthetic_textile_test.cc DEPS textile::photometric textile::synth textile::testing)
textile_add_test(NAME light_subset_test SRCS light_subset_test.cc DEPS textile::photometric textile::io textile::testing)

# The slab-parallel reconstruction under real mpirun: distributed_reconstruct_test launches
# distributed_reconstruct_check with 1-4 ranks.
add_executable(distributed_reconstruct_check distributed_reconstruct_check.cc ${TEXTILE_SANITIZER_MPI_OBJECTS})
target_link_libraries(distributed_reconstruct_check PRIVATE textile::photometric textile::io)
target_include_directories(distributed_reconstruct_check PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(distributed_reconstruct_check PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
textile_add_test(NAME distributed_reconstruct_test SRCS distributed_reconstruct_test.cc
  DEPS textile::photometric textile::io textile::testing nlohmann_json::nlohmann_json)
target_compile_definitions(distributed_reconstruct_test PRIVATE ${TEXTILE_MPIEXEC_DEF}
  TEXTILE_DIST_CHECK="$<TARGET_FILE:distributed_reconstruct_check>")
add_dependencies(distributed_reconstruct_test distributed_reconstruct_check)
textile_add_test(NAME semi_calibrated_test SRCS semi_calibrated_test.cc DEPS textile::photometric textile::io textile::testing)
