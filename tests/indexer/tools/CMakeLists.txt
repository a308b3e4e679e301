# The indexer's programs end to end (real textile-index under mpirun, a RocksDB store on disk).
textile_add_test(NAME textile_store_test SRCS textile_store_test.cc
  DEPS textile::store textile::testing opencv_imgcodecs opencv_imgproc RocksDB::rocksdb-shared)
target_compile_definitions(textile_store_test PRIVATE TEXTILE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(textile_store_test textile-index textile-store textile-reconstruct)
