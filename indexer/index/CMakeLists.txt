# textile::index: the MPI batch indexer (catalogue -> reconstruction -> features -> store).
textile_add_library(NAME index
  SRCS content_hash.cc featurise.cc work_result.cc sample_indexer.cc work_queue.cc
       distributed_integration.cc progress.cc index_job.cc
  DEPS textile::store textile::photometric textile::features textile::core textile::fftw_mpi
       MPI::MPI_CXX
  PRIVATE_DEPS nlohmann_json::nlohmann_json spdlog::spdlog)

textile_add_executable(NAME textile-index SRCS index_main.cc
  DEPS textile::index CLI11::CLI11 spdlog::spdlog)

# build/bin/textile-index-bench: samples/s for 1 and 2 ranks, overhead with 8 ranks (README).
set(TEXTILE_BIN_DIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
configure_file(textile_index_bench.sh.in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/textile-index-bench
  @ONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
  WORLD_READ WORLD_EXECUTE)
