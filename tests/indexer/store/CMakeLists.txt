include(${CMAKE_CURRENT_SOURCE_DIR}/prefixed_test.cmake)
textile_add_prefixed_test(NAME feature_store_test PREFIX store SRCS feature_store_test.cc
  DEPS textile::store opencv_core RocksDB::rocksdb-shared nlohmann_json::nlohmann_json LABELS store)
