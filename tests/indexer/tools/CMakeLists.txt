# The indexer's programs end to end (each test runs the program it is named after).
textile_add_test(NAME tools_textile_reconstruct_test SRCS textile_reconstruct_test.cc
  DEPS textile::photometric textile::io textile::testing nlohmann_json::nlohmann_json)
add_dependencies(tools_textile_reconstruct_test textile-reconstruct)
textile_add_test(NAME tools_textile_features_test SRCS textile_features_test.cc
  DEPS textile::features textile::photometric textile::testing nlohmann_json::nlohmann_json)
add_dependencies(tools_textile_features_test textile-features)
textile_add_test(NAME tools_textile_synth_test SRCS textile_synth_test.cc DEPS textile::testing)
add_dependencies(tools_textile_synth_test textile-synth)
textile_add_test(NAME tools_reconstruct_flags_test SRCS reconstruct_flags_test.cc
  DEPS textile::tool_flags textile::testing)
add_dependencies(tools_reconstruct_flags_test textile-reconstruct textile-features textile-index)

# textile-store on a real store (textile-index under mpirun, RocksDB on disk).
textile_add_test(NAME textile_store_test SRCS textile_store_test.cc
  DEPS textile::store textile::io textile::testing opencv_imgcodecs opencv_imgproc RocksDB::rocksdb-shared)
target_compile_definitions(textile_store_test PRIVATE ${TEXTILE_MPIEXEC_DEF})
add_dependencies(textile_store_test textile-index textile-store textile-reconstruct)

# textile-index-bench's JSON and chart on a tiny catalogue (textile-synth, mpirun, gnuplot).
textile_add_test(NAME tools_textile_index_bench_test SRCS textile_index_bench_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(tools_textile_index_bench_test textile-index textile-synth)

# textile-calibrate on a rig rendered by textile-synth --calibration-only.
textile_add_test(NAME tools_textile_calibrate_test SRCS textile_calibrate_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(tools_textile_calibrate_test textile-calibrate textile-synth)
