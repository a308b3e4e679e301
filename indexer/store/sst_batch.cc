#include "indexer/store/sst_batch.h"

#include <algorithm>
#include <cstdio>

#include <rocksdb/sst_file_writer.h>

#include "indexer/store/byte_codec.h"
#include "indexer/store/feature_store.h"
#include "indexer/store/rocksdb_options.h"
#include "indexer/store/schema.h"

namespace textile::store {
namespace fs = std::filesystem;
namespace {

void PutStrings(ByteWriter* out, const std::vector<std::string>& strings) {
  out->Put<uint64_t>(strings.size());
  for (const auto& s : strings) out->PutBytes(s);
}

std::vector<std::string> GetStrings(ByteReader* in) {
  std::vector<std::string> out(in->Get<uint64_t>());
  for (auto& s : out) s = in->Bytes();
  return out;
}

uint64_t Bytes(const std::pair<std::string, std::string>& row) {
  return row.first.size() + row.second.size();
}

}  // namespace

std::string SstBatch::Serialize() const {
  ByteWriter out;
  out.Put<uint64_t>(files.size());
  for (const auto& f : files) out.PutBytes(f.cf), out.PutBytes(f.path);
  PutStrings(&out, sample_ids);
  out.Put<uint64_t>(replaced.size());
  for (const auto& r : replaced) {
    out.PutBytes(r.id);
    PutStrings(&out, r.map_keys);
    PutStrings(&out, r.feature_keys);
  }
  out.Put(bytes);
  return out.Take();
}

SstBatch SstBatch::Parse(std::string_view bytes) {
  ByteReader in(bytes, "SstBatch");
  SstBatch b;
  b.files.resize(in.Get<uint64_t>());
  for (auto& f : b.files) f.cf = in.Bytes(), f.path = in.Bytes();
  b.sample_ids = GetStrings(&in);
  b.replaced.resize(in.Get<uint64_t>());
  for (auto& r : b.replaced) {
    r.id = in.Bytes();
    r.map_keys = GetStrings(&in);
    r.feature_keys = GetStrings(&in);
  }
  b.bytes = in.Get<uint64_t>();
  if (!in.AtEnd()) throw std::runtime_error("SstBatch: trailing bytes");
  return b;
}

fs::path StagingDir(const fs::path& db) { return db / "staging"; }

SstBatchWriter::SstBatchWriter(fs::path dir, std::string prefix)
    : dir_(std::move(dir)), prefix_(std::move(prefix)) {}

void SstBatchWriter::Add(SampleRecords records, bool replaces) {
  SampleRows rows = ToRows(std::move(records));
  if (replaces)
    replaced_.push_back({rows.id,
                         {rows.meta.map_keys().begin(), rows.meta.map_keys().end()},
                         {rows.meta.feature_keys().begin(), rows.meta.feature_keys().end()}});
  for (auto& row : rows.maps) bytes_ += Bytes(row), maps_.push_back(std::move(row));
  for (auto& row : rows.features) bytes_ += Bytes(row), features_.push_back(std::move(row));
  samples_.emplace_back(rows.id, rows.meta.SerializeAsString());
  bytes_ += Bytes(samples_.back());
  ids_.push_back(std::move(rows.id));
}

SstBatch SstBatchWriter::Finish() {
  SstBatch batch;
  if (ids_.empty()) return batch;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw StoreError("cannot create " + dir_.string() + ": " + ec.message());
  char number[16];
  std::snprintf(number, sizeof(number), "%06lld", static_cast<long long>(sequence_++));
  for (auto [cf, rows] : {std::pair{kSamplesCf, &samples_}, std::pair{kMapsCf, &maps_},
                          std::pair{kFeaturesCf, &features_}}) {
    if (rows->empty()) continue;
    std::sort(rows->begin(), rows->end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::string path =
        (dir_ / (prefix_ + "-" + number + "-" + std::string(cf) + ".sst")).string();
    const rocksdb::Options options(StoreDbOptions(), StoreColumnFamilyOptions(cf));
    rocksdb::SstFileWriter writer(rocksdb::EnvOptions(), options);
    auto check = [&](const rocksdb::Status& status, const char* what) {
      if (!status.ok()) throw StoreError("SST batch " + path + ": " + what + ": " + status.ToString());
    };
    check(writer.Open(path), "open");
    for (const auto& [key, value] : *rows) check(writer.Put(key, value), "put");
    rocksdb::ExternalSstFileInfo info;
    check(writer.Finish(&info), "finish");
    batch.files.push_back({std::string(cf), path});
    batch.bytes += info.file_size;
    rows->clear();
  }
  batch.sample_ids = std::move(ids_);
  batch.replaced = std::move(replaced_);
  ids_.clear();
  replaced_.clear();
  bytes_ = 0;
  return batch;
}

}  // namespace textile::store
