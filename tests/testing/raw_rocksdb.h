#pragma once

// A closed feature store opened with RocksDB itself, every column family, for tests that write
// what store::FeatureStore never writes (an unknown schema, a corrupt or a missing record).

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <rocksdb/db.h>

namespace textile::testing {

class RawRocksDb {
 public:
  // Throws std::runtime_error naming the directory and RocksDB's status.
  explicit RawRocksDb(const std::filesystem::path& dir) {
    const rocksdb::Options options;
    std::vector<std::string> names;
    Check(rocksdb::DB::ListColumnFamilies(options, dir.string(), &names), dir);
    std::vector<rocksdb::ColumnFamilyDescriptor> descriptors;
    for (const std::string& name : names)
      descriptors.emplace_back(name, rocksdb::ColumnFamilyOptions());
    rocksdb::DB* db = nullptr;
    Check(rocksdb::DB::Open(options, dir.string(), descriptors, &handles_, &db), dir);
    db_.reset(db);
  }
  ~RawRocksDb() {
    for (rocksdb::ColumnFamilyHandle* handle : handles_) db_->DestroyColumnFamilyHandle(handle);
  }
  RawRocksDb(const RawRocksDb&) = delete;
  RawRocksDb& operator=(const RawRocksDb&) = delete;

  rocksdb::DB* operator->() const { return db_.get(); }

  // The column family `name`; throws std::out_of_range when the store has none of that name.
  rocksdb::ColumnFamilyHandle* cf(std::string_view name) const {
    for (rocksdb::ColumnFamilyHandle* handle : handles_)
      if (handle->GetName() == name) return handle;
    throw std::out_of_range("no column family '" + std::string(name) + "'");
  }

 private:
  static void Check(const rocksdb::Status& status, const std::filesystem::path& dir) {
    if (!status.ok()) throw std::runtime_error(dir.string() + ": " + status.ToString());
  }

  std::vector<rocksdb::ColumnFamilyHandle*> handles_;
  std::unique_ptr<rocksdb::DB> db_;
};

}  // namespace textile::testing
