# textile::testing (test-only code and helpers) first, then one folder per source module.
add_subdirectory(testing)
# Tests that launch real mpirun use the launcher CMake found (tests/testing/mpi_test_util.h).
set(TEXTILE_MPIEXEC_DEF TEXTILE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_subdirectory(indexer)
add_subdirectory(query)
add_subdirectory(render)
add_subdirectory(fuzz)
add_subdirectory(deploy)
