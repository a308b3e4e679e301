textile_add_test(NAME feature_store_test SRCS feature_store_test.cc
  DEPS textile::store textile::testing opencv_core RocksDB::rocksdb-shared nlohmann_json::nlohmann_json)
textile_add_test(NAME map_codec_test SRCS map_codec_test.cc DEPS textile::store opencv_core)
textile_add_test(NAME byte_codec_test SRCS byte_codec_test.cc DEPS textile::store)
textile_add_test(NAME surface_records_test SRCS surface_records_test.cc
  DEPS textile::store textile::io textile::photometric textile::testing opencv_imgproc
       opencv_imgcodecs nlohmann_json::nlohmann_json)
textile_add_test(NAME compaction_queue_test SRCS compaction_queue_test.cc
  DEPS textile::store textile::testing RocksDB::rocksdb-shared)
textile_add_test(NAME gpu_maps_test SRCS gpu_maps_test.cc DEPS textile::store opencv_core)
