# textile::store: the RocksDB feature store shared by the indexer, the query and the render service.
textile_add_library(NAME store
  SRCS feature_store.cc rocksdb_options.cc sst_batch.cc sample_records.cc map_codec.cc gpu_maps.cc
       surface_records.cc compaction_queue.cc
  DEPS textile::core textile::proto RocksDB::rocksdb-shared opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
