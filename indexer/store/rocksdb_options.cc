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
  // Features compress ~2x with LZ4; maps: see schema.h.
  options.compression = rocksdb::kLZ4Compression;
  return options;
}

}  // namespace textile::store
