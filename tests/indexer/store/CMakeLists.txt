textile_add_test(NAME feature_store_test SRCS feature_store_test.cc
  DEPS textile::store opencv_core RocksDB::rocksdb-shared nlohmann_json::nlohmann_json)
