# The query module's programs (build/bin/).
textile_add_executable(NAME textile-fusion-study SRCS textile_fusion_study_main.cc
  DEPS textile::eval textile::ranking textile::features textile::photometric textile::io textile::tool_flags
       nlohmann_json::nlohmann_json)
# The query service's programs (build/bin/).
textile_add_executable(NAME textile-query-server MPI SRCS textile_query_server_main.cc
  DEPS textile::query_service textile::tool_flags CLI11::CLI11 MPI::MPI_CXX)
textile_add_executable(NAME textile-query SRCS textile_query_main.cc
  DEPS textile::query_service CLI11::CLI11 MPI::MPI_CXX)
textile_add_executable(NAME textile-query-bench
  SRCS textile_query_bench_main.cc bench_catalogue.cc
  DEPS textile::query_service textile::io RocksDB::rocksdb-shared CLI11::CLI11 nlohmann_json::nlohmann_json)
textile_add_executable(NAME textile-query-load SRCS textile_query_load_main.cc
  DEPS textile::query_service textile::io CLI11::CLI11 nlohmann_json::nlohmann_json)
textile_add_executable(NAME textile-eval SRCS textile_eval_main.cc
  DEPS textile::eval textile::tool_flags CLI11::CLI11 nlohmann_json::nlohmann_json)
textile_add_executable(NAME textile-eval-check SRCS textile_eval_check_main.cc
  DEPS textile::eval CLI11::CLI11 nlohmann_json::nlohmann_json)
