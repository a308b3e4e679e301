# The indexer's programs end to end.
textile_add_test(NAME tools_reconstruct_flags_test SRCS reconstruct_flags_test.cc
  DEPS textile::tool_flags)
add_dependencies(tools_reconstruct_flags_test textile-reconstruct textile-features textile-index)

# textile-store on a real store (textile-index under mpirun, RocksDB on disk).
textile_add_test(NAME textile_store_test SRCS textile_store_test.cc
  DEPS textile::store textile::io textile::testing opencv_imgcodecs opencv_imgproc RocksDB::rocksdb-shared)
target_compile_definitions(textile_store_test PRIVATE ${TEXTILE_MPIEXEC_DEF})
add_dependencies(textile_store_test textile-index textile-store textile-reconstruct)
