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
  // compute may cost (docs/benchmarks.md, store_benchmark); the float mantissas do not compress.
  options.compression = cf == kMapsCf ? rocksdb::kNoCompression : rocksdb::kLZ4Compression;
  if (cf == kFeaturesCf) {
    // Features are keyed method/data/id, so every batch of samples (an SST batch, a memtable
    // flush) spans the whole key space: its file lands in L0, and each L0 -> L1 compaction
    // rewrites all of L1, a cost per sample that grows with the store. Compacting 32 files at a
    // time instead of 4 rewrites L1 8x less often (this compaction
    // was most of the writer rank's CPU per sample on the SST path); a table scan merges at most
    // ~32 more sorted files.
    options.level0_file_num_compaction_trigger = 32;
    options.level0_slowdown_writes_trigger = 64;
    options.level0_stop_writes_trigger = 128;
  }
  return options;
}

}  // namespace textile::store
