textile_add_test(NAME work_result_test SRCS work_result_test.cc
  DEPS textile::index)
textile_add_test(NAME content_hash_test SRCS content_hash_test.cc
  DEPS textile::index textile::testing PkgConfig::XXHASH)
textile_add_test(NAME work_queue_test SRCS work_queue_test.cc
  DEPS textile::index textile::testing)
target_compile_definitions(work_queue_test PRIVATE ${TEXTILE_MPIEXEC_DEF}
  TEXTILE_WORK_QUEUE_CHECK="$<TARGET_FILE:work_queue_check>")

# work_queue_test runs this under real mpirun (the queue is MPI point-to-point).
add_executable(work_queue_check work_queue_check.cc ${TEXTILE_SANITIZER_MPI_OBJECTS})
target_link_libraries(work_queue_check PRIVATE textile::index)
set_target_properties(work_queue_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(work_queue_test work_queue_check)

# End to end: real mpirun on textile-index, real RocksDB on disk.
textile_add_test(NAME index_job_test SRCS index_job_test.cc
  DEPS textile::index textile::testing nlohmann_json::nlohmann_json)
target_compile_definitions(index_job_test PRIVATE ${TEXTILE_MPIEXEC_DEF}
  TEXTILE_INDEX_BIN="$<TARGET_FILE:textile-index>")
add_dependencies(index_job_test textile-index)

# Faults on disk (a file size limit, a full tmpfs, a corrupt SST, a torn WAL, a read-only store)
# under real mpirun on textile-index.
textile_add_test(NAME store_fault_test SRCS store_fault_test.cc
  DEPS textile::store textile::io textile::testing RocksDB::rocksdb-shared nlohmann_json::nlohmann_json)
target_compile_definitions(store_fault_test PRIVATE ${TEXTILE_MPIEXEC_DEF}
  TEXTILE_INDEX_BIN="$<TARGET_FILE:textile-index>")
add_dependencies(store_fault_test textile-index)
