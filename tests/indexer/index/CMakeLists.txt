textile_add_test(NAME work_result_test SRCS work_result_test.cc
  DEPS textile::index)
textile_add_test(NAME content_hash_test SRCS content_hash_test.cc
  DEPS textile::index textile::testing opencv_imgcodecs)

# MPI tests launch real mpirun (the launcher CMake found) on helper programs and on textile-index.
add_executable(distributed_integration_check distributed_integration_check.cc)
target_link_libraries(distributed_integration_check PRIVATE textile::index)
set_target_properties(distributed_integration_check PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
set(TEXTILE_MPI_TEST_DEFS TEXTILE_MPIEXEC="${MPIEXEC_EXECUTABLE}"
  TEXTILE_DIST_CHECK="$<TARGET_FILE:distributed_integration_check>"
  TEXTILE_INDEX_BIN="$<TARGET_FILE:textile-index>")

textile_add_test(NAME distributed_integration_test SRCS distributed_integration_test.cc
  DEPS textile::index textile::testing opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(distributed_integration_test PRIVATE ${TEXTILE_MPI_TEST_DEFS})
add_dependencies(distributed_integration_test distributed_integration_check)

textile_add_test(NAME index_job_test SRCS index_job_test.cc
  DEPS textile::index textile::testing opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(index_job_test PRIVATE ${TEXTILE_MPI_TEST_DEFS})
add_dependencies(index_job_test textile-index)
