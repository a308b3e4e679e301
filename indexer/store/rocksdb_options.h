#pragma once

#include <string_view>

#include <rocksdb/options.h>

namespace textile::store {

// The RocksDB options of the feature store, in one place: FeatureStore::Open and the worker
// ranks' SstFileWriter (sst_batch.h) must agree on them, or an ingested file would be compressed
// or ordered differently from what the column family expects.
rocksdb::DBOptions StoreDbOptions();
// Per column family (schema.h): block compression chosen by measurement (docs/benchmarks.md,
// store_benchmark).
rocksdb::ColumnFamilyOptions StoreColumnFamilyOptions(std::string_view cf);

}  // namespace textile::store
