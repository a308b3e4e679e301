# textile::index: the MPI batch indexer (catalogue -> reconstruction -> features -> store).
textile_add_library(NAME index
  SRCS content_hash.cc work_result.cc sample_indexer.cc
       idle_wait.cc work_queue.cc remote_compaction.cc index_job.cc
  DEPS textile::store textile::io textile::photometric textile::features textile::core
       MPI::MPI_CXX
  PRIVATE_DEPS nlohmann_json::nlohmann_json spdlog::spdlog PkgConfig::XXHASH)
