# The indexer's programs (build/bin/): one *_main.cc per tool, one *_benchmark.cc per benchmark.
# textile::tool_flags: command-line flags that several programs share (one registration each).
textile_add_library(NAME tool_flags SRCS reconstruct_flags.cc image_limit_flags.cc
  DEPS textile::photometric textile::io CLI11::CLI11)

textile_add_executable(NAME textile-reconstruct SRCS textile_reconstruct_main.cc
  DEPS textile::photometric textile::io textile::tool_flags nlohmann_json::nlohmann_json)
textile_add_executable(NAME textile-light-study SRCS textile_light_study_main.cc
  DEPS textile::photometric textile::io CLI11::CLI11)
textile_add_executable(NAME textile-calibrate SRCS textile_calibrate_main.cc
  DEPS textile::calibration CLI11::CLI11)
textile_add_executable(NAME textile-synth SRCS textile_synth_main.cc
  DEPS textile::synth CLI11::CLI11)
textile_add_executable(NAME textile-features SRCS textile_features_main.cc
  DEPS textile::features textile::photometric textile::io textile::tool_flags)
textile_add_executable(NAME textile-index MPI SRCS textile_index_main.cc
  DEPS textile::index textile::tool_flags spdlog::spdlog)
# learn-fusion fits rankings with the evaluation's code (query/eval) on the tables the query
# service loads (query/search).
textile_add_executable(NAME textile-store SRCS textile_store_main.cc learn_fusion_command.cc
  DEPS textile::store textile::io textile::eval textile::search CLI11::CLI11
       nlohmann_json::nlohmann_json)

textile_add_benchmark(NAME photometric_benchmark SRCS photometric_benchmark.cc
  DEPS textile::photometric textile::io)
textile_add_benchmark(NAME synth_benchmark SRCS synth_benchmark.cc DEPS textile::synth)
textile_add_benchmark(NAME features_benchmark SRCS features_benchmark.cc
  DEPS textile::features textile::testing)
textile_add_benchmark(NAME store_benchmark SRCS store_benchmark.cc
  DEPS textile::store textile::photometric textile::synth)

# build/bin/textile-index-bench: samples/s and stages per size and rank count, the writer ceiling
# (docs/benchmarks.md).
set(TEXTILE_BIN_DIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
configure_file(textile_index_bench.sh.in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/textile-index-bench
  @ONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
  WORLD_READ WORLD_EXECUTE)
# build/bin/textile-index-long-run: a long catalogue killed halfway and resumed
# (docs/benchmarks.md).
configure_file(textile_index_long_run.py.in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/textile-index-long-run
  @ONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
  WORLD_READ WORLD_EXECUTE)
textile_add_benchmark(NAME decode_benchmark SRCS decode_benchmark.cc DEPS textile::io textile::synth)
