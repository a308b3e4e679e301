#include "indexer/store/rocksdb_options.h"

#include "indexer/store/schema.h"

namespace textile::store {

rocksdb::DBOptions StoreDbOptions() {
  rocksdb::DBOptions options;
  options.info_log_level = rocksdb::WARN_LEVEL;
  options.keep_log_file_num = 3;
  return options;
}

rocksdb::ColumnFamilyOptions StoreColumnFamilyOptions(std::string_view cf) {
  rocksdb::ColumnFamilyOptions options;
  // Features compress ~2x with LZ4. Maps are stored uncompressed: on a 256 x 256 sample
  // (store_benchmark, BM_MapsBlockCompression) LZ4 takes raw RGBA8 + float maps from 2,369 to
  // 2,232 KiB (-6 %) for 1.8 ms more CPU per sample, a third of what the work around the
  // compute may cost (README, "Indexer throughput"); the float mantissas do not compress.
  options.compression = cf == kMapsCf ? rocksdb::kNoCompression : rocksdb::kLZ4Compression;
  return options;
}

}  // namespace textile::store
