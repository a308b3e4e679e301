#include "query/service/catalogue_loader.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <span>
#include <thread>

#include <xxhash.h>

#include "indexer/features/feature_proto.h"
#include "indexer/store/schema.h"
#include "query/tables/feature_record.h"
#include "query/search/fusion.h"
#include "query/service/shard.h"

namespace textile::query {
namespace {

// What identifies one indexed version of a sample: a re-index writes a new time and job.
uint64_t Version(const proto::SampleMeta& meta) {
  const std::string key =
      meta.content_hash() + "|" + std::to_string(meta.indexed_unix_ms()) + "|" + meta.job_id();
  return XXH3_64bits(key.data(), key.size());
}

// The same layout as `layout` without a full parse (method and data are the table's key).
bool SameShape(const proto::FeatureVector& p, const TableLayout& layout) {
  if (p.values_size() != layout.dims() || size_t(p.parts_size()) != layout.parts().size())
    return false;
  for (int i = 0; i < p.parts_size(); ++i) {
    const auto& a = p.parts(i);
    const auto& b = layout.parts()[i];
    if (a.offset() != b.offset || a.size() != b.size || a.has_axis() != b.axis.has_value())
      return false;
    if (a.has_axis() && (a.axis().length() != b.axis->length || a.axis().stride() != b.axis->stride ||
                         a.axis().degrees_per_bin() != b.axis->degrees_per_bin))
      return false;
  }
  return true;
}

// One id range of one store table, read by one thread: `rows` of the slots [first, end) filled.
struct IdRange {
  size_t group;          // the store table and the tables loaded from it
  uint32_t first, end;   // slots
  uint32_t rows = 0;
};

// Reads the records of an id range into the rows of the tables loaded from its store table: each
// record is decoded straight into the row of the first table (an untransformed one if there is
// one) and copied, or transformed, into the others. Slots follow id order, and so do the records,
// so a cursor finds a record's slot.
class RangeReader {
 public:
  // make_tables: the tables loaded from the store table, made (once, for every range) from the
  // first record that has to be parsed in full.
  using MakeTables = std::function<std::vector<FeatureTable*>(const proto::FeatureVector&)>;
  RangeReader(IdRange& range, const std::vector<std::string>& ids,
              const std::unordered_map<std::string, uint32_t>& slot_of, MakeTables make_tables)
      : range_(range), ids_(ids), slot_of_(slot_of), make_tables_(std::move(make_tables)),
        cursor_(range.first) {}

  void Read(std::string_view key, std::string_view value) {
    const uint32_t row = range_.first + range_.rows;
    // Decoded straight into the next row only while the range has rows left: past its last
    // sample, records are other shards' (or have no sample record), and the row after the range
    // is the next range's (or past the table's end).
    const bool row_free = row < range_.end;
    float* direct = reader_ ? Destination(row, row_free) : nullptr;
    std::string_view id;
    if (!reader_ || !reader_->Read(value, &id, direct)) {
      if (!parsed_.ParseFromArray(value.data(), int(value.size())))
        throw store::StoreError("corrupt FeatureVector " + std::string(key));
      id = parsed_.sample_id();
      if (!slot_of_.count(parsed_.sample_id())) return;  // another shard's, or no sample
      if (out_.empty()) {
        out_ = make_tables_(parsed_);
        reader_.emplace(dims());
        raw_.resize(dims());
        direct = Destination(row, row_free);
      }
      if (!SameShape(parsed_, out_.front()->layout())) {
        ++skipped_;
        return;
      }
      if (!reader_->has_reference()) reader_->SetReference(value);
      std::copy(parsed_.values().begin(), parsed_.values().end(), direct);
    }
    const std::optional<uint32_t> slot = SlotOf(id);
    if (!slot) return;  // another shard's, or no sample record
    if (!row_free)
      throw store::StoreError("feature record " + std::string(key) +
                              " has no row left in its id range");
    ++range_.rows;
    const std::span<const float> values(direct, dims());
    for (FeatureTable* table : out_) {
      table->set_slot(row, *slot);
      float* to = table->mutable_values(row);
      if (to == direct) continue;
      std::copy(values.begin(), values.end(), to);
      table->layout().ApplyTransform({to, values.size()}, id);
    }
  }

  // Records of the store table whose layout differs from the loaded tables'.
  size_t skipped() const { return skipped_; }

 private:
  size_t dims() const { return size_t(out_.front()->layout().dims()); }

  float* Destination(uint32_t row, bool row_free) {
    return out_.front()->layout().transform() == Transform::kNone && row_free
               ? out_.front()->mutable_values(row)
               : raw_.data();
  }

  // The next slots in id order, else (an id out of order) a lookup.
  std::optional<uint32_t> SlotOf(std::string_view id) {
    while (cursor_ < range_.end && ids_[cursor_] < id) ++cursor_;
    if (cursor_ < range_.end && ids_[cursor_] == id) return cursor_++;
    auto it = slot_of_.find(std::string(id));
    if (it == slot_of_.end()) return std::nullopt;
    return it->second;
  }

  IdRange& range_;
  const std::vector<std::string>& ids_;
  const std::unordered_map<std::string, uint32_t>& slot_of_;
  MakeTables make_tables_;
  uint32_t cursor_;
  std::vector<FeatureTable*> out_;
  std::optional<FeatureRecordReader> reader_;
  proto::FeatureVector parsed_;  // records the fast reader leaves to the full parse
  std::vector<float> raw_;
  size_t skipped_ = 0;
};

}  // namespace

CatalogueLoader::CatalogueLoader(const store::FeatureStore& store, CatalogueOptions options)
    : store_(store), options_(std::move(options)) {
  if (!options_.segment.fused_indexes) options_.segment.fused_indexes = DefaultFusionIndexes;
  if (!options_.segment.log) options_.segment.log = options_.log;
}

void CatalogueLoader::Log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

std::vector<TableKey> CatalogueLoader::KeysFrom(const TableKey& store_table) const {
  if (options_.tables.empty()) return DefaultTables({store_table});
  std::vector<TableKey> out;
  for (const TableKey& key : options_.tables)
    if (key.Base() == store_table) out.push_back(key);
  return out;
}

std::shared_ptr<Snapshot> CatalogueLoader::FullLoad() {
  auto snapshot = std::make_shared<Snapshot>();
  snapshot->sequence = store_.LatestSequence();
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();  // the process's, all threads
  auto elapsed = [&] {
    return std::to_string(
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
           " s, " + std::to_string(double(std::clock() - cpu_start) / CLOCKS_PER_SEC) +
           " s CPU since the load began";
  };
  SegmentBuilder builder;
  std::unordered_map<std::string, uint32_t> slot_of;
  versions_.clear();
  store_.ForEachSample([&](const proto::SampleMeta& meta) {
    if (ShardOf(meta.id(), options_.shards) != options_.shard) return;
    slot_of.emplace(meta.id(), builder.AddSample(meta.id(), meta.class_name()));
    versions_[meta.id()] = Version(meta);
  });

  Log("loading: " + std::to_string(slot_of.size()) + " samples listed (" + elapsed() + ")");
  // The store tables to read, each with the tables loaded from it (its own, transformed ones).
  std::vector<TableKey> store_tables;
  for (const auto& [method, data] : store_.ListFeatureTables()) store_tables.push_back({method, data});
  std::vector<TableKey> tables;  // loaded
  std::vector<std::pair<TableKey, std::vector<size_t>>> groups;  // store table, loaded indices
  for (const TableKey& base : store_tables) {
    std::vector<size_t> loaded;
    for (const TableKey& key : KeysFrom(base)) {
      loaded.push_back(tables.size());
      tables.push_back(key);
    }
    if (!loaded.empty()) groups.emplace_back(base, std::move(loaded));
  }
  for (const TableKey& key : options_.tables)
    if (std::find(tables.begin(), tables.end(), key) == tables.end())
      Log("table " + key.ToString() + " is not in the store (yet)");

  // Each store table is read in id ranges, several threads at once (RocksDB iterators read
  // concurrently): a range's rows go to the table rows of its slots (slots follow id order),
  // and the rows of samples without the table are closed up afterwards. A transformed table
  // gets the transformed values (the stored bytes never change).
  std::vector<std::string> ids(slot_of.size());
  for (const auto& [id, slot] : slot_of) ids[slot] = id;
  const int threads = std::max(1, options_.threads);
  // Several ranges per thread, so the last ones finish together.
  const size_t ranges = ids.size() < 1000 ? 1 : size_t(4 * threads);
  std::vector<IdRange> parts;
  for (size_t g = 0; g < groups.size(); ++g)
    for (size_t r = 0; r < ranges; ++r)
      parts.push_back({g, uint32_t(ids.size() * r / ranges), uint32_t(ids.size() * (r + 1) / ranges)});
  std::vector<std::optional<FeatureTable>> built(tables.size());
  std::vector<size_t> skipped(groups.size(), 0);
  std::mutex mutex;
  std::vector<std::string> errors;
  // The tables loaded from a group's store table, made by the first range that needs them.
  auto tables_of = [&](size_t group, const proto::FeatureVector& p) {
    std::lock_guard<std::mutex> lock(mutex);
    const features::FeatureVector example = features::FromProto(p);
    std::vector<FeatureTable*> out;
    for (size_t t : groups[group].second) {
      auto& table = built[t];
      if (!table) {
        table.emplace(std::make_shared<const TableLayout>(example, tables[t].transform));
        table->Allocate(ids.size());
      }
      out.push_back(&*table);
    }
    std::stable_partition(out.begin(), out.end(), [](const FeatureTable* t) {
      return t->layout().transform() == Transform::kNone;
    });
    return out;
  };
  size_t next = 0;
  auto worker = [&]() {
    for (;;) {
      IdRange* part;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= parts.size()) return;
        part = &parts[next++];
      }
      // A plain reference: clang 14 cannot capture a structured binding in a lambda.
      const auto& base = groups[part->group].first;
      const size_t group = part->group;
      RangeReader reader(*part, ids, slot_of,
                         [&](const proto::FeatureVector& p) { return tables_of(group, p); });
      try {
        store_.ForEachFeatureRecord(
            base.method, base.data,
            [&](std::string_view key, std::string_view value) { reader.Read(key, value); },
            part->first < ids.size() ? std::string_view(ids[part->first]) : std::string_view(),
            part->end < ids.size() ? std::string_view(ids[part->end]) : std::string_view());
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        errors.push_back(base.ToString() + ": " + e.what());
        continue;
      }
      std::lock_guard<std::mutex> lock(mutex);
      skipped[part->group] += reader.skipped();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < std::max<int>(1, std::min<int>(threads, int(parts.size()))); ++i)
    pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!errors.empty()) throw store::StoreError("loading the catalogue: " + errors.front());
  for (size_t g = 0; g < groups.size(); ++g) {
    if (skipped[g])
      Log("table " + groups[g].first.ToString() + ": " + std::to_string(skipped[g]) +
          " vectors with another layout skipped");
    std::vector<std::pair<uint32_t, uint32_t>> runs;
    for (const IdRange& p : parts)
      if (p.group == g) runs.emplace_back(p.first, p.rows);
    for (size_t t : groups[g].second) {
      if (!built[t]) continue;
      built[t]->KeepRuns(runs);
      Log("loading: table " + tables[t].ToString() + ", " + std::to_string(built[t]->rows()) +
          " vectors read (" + elapsed() + ")");
      builder.AddTable(std::move(*built[t]));
    }
  }

  snapshot->segments.push_back(builder.Build(options_.segment));
  snapshot->hidden.push_back(nullptr);
  return snapshot;
}

std::shared_ptr<Snapshot> CatalogueLoader::Update(const std::shared_ptr<const Snapshot>& current,
                                                  bool* changed) {
  if (!current) {
    if (changed) *changed = true;
    return FullLoad();
  }
  auto next = std::make_shared<Snapshot>(*current);
  next->sequence = store_.LatestSequence();

  // Which samples of this shard were added, re-indexed or deleted.
  std::vector<proto::SampleMeta> fresh;
  std::set<std::string> gone;
  std::unordered_map<std::string, uint64_t> seen;
  store_.ForEachSample([&](const proto::SampleMeta& meta) {
    if (ShardOf(meta.id(), options_.shards) != options_.shard) return;
    const uint64_t version = Version(meta);
    seen.emplace(meta.id(), version);
    auto it = versions_.find(meta.id());
    if (it == versions_.end()) {
      fresh.push_back(meta);
    } else if (it->second != version) {
      fresh.push_back(meta);
      gone.insert(meta.id());
    }
  });
  for (const auto& [id, version] : versions_)
    if (!seen.count(id)) gone.insert(id);
  if (changed) *changed = !fresh.empty() || !gone.empty();
  if (fresh.empty() && gone.empty()) return next;

  // Hide the old versions (copy-on-write per segment).
  for (const std::string& id : gone) {
    const auto where = next->Find(id);
    if (!where) continue;
    auto& hidden = next->hidden[where->segment];
    auto copy = hidden ? std::make_shared<std::vector<bool>>(*hidden)
                       : std::make_shared<std::vector<bool>>(next->segments[where->segment]->size());
    (*copy)[where->slot] = true;
    hidden = copy;
  }

  // The new versions, one segment.
  const auto layouts = next->Layouts();
  SegmentBuilder builder;
  for (const proto::SampleMeta& meta : fresh) {
    const uint32_t slot = builder.AddSample(meta.id(), meta.class_name());
    for (const std::string& feature_key : meta.feature_keys()) {
      TableKey base;
      if (!TableOfFeatureKey(feature_key, &base)) continue;
      const std::vector<TableKey> keys = KeysFrom(base);
      if (keys.empty()) continue;
      const auto p = store_.GetFeature(base.method, base.data, meta.id());
      if (!p) {
        Log("sample '" + meta.id() + "': " + feature_key + " listed but absent");
        continue;
      }
      for (const TableKey& key : keys) {
        try {
          features::FeatureVector v = features::FromProto(*p);
          auto layout = layouts.find(key);
          std::shared_ptr<const TableLayout> l =
              layout != layouts.end() ? layout->second
                                      : std::make_shared<const TableLayout>(v, key.transform);
          if (!l->Matches(v)) {
            Log("sample '" + meta.id() + "': " + key.ToString() +
                " vector's layout differs from the table's; skipped");
            continue;
          }
          l->ApplyTransform(v.values, meta.id());
          builder.AddVector(slot, l, v.values);
        } catch (const std::exception& e) {
          Log("sample '" + meta.id() + "': " + key.ToString() + ": " + e.what());
        }
      }
    }
  }
  versions_ = std::move(seen);
  if (builder.size() > 0) {
    next->segments.push_back(builder.Build(options_.segment));
    next->hidden.push_back(nullptr);
  }

  // Merge the smallest adjacent pair until few segments remain.
  auto visible = [&](size_t s) {
    size_t n = next->segments[s]->size();
    if (next->hidden[s])
      for (bool h : *next->hidden[s]) n -= h;
    return n;
  };
  while (next->segments.size() > size_t(std::max(1, options_.max_segments))) {
    size_t best = 0, best_size = SIZE_MAX;
    for (size_t s = 0; s + 1 < next->segments.size(); ++s) {
      const size_t size = visible(s) + visible(s + 1);
      if (size < best_size) best = s, best_size = size;
    }
    SegmentBuilder merged;
    for (size_t s = best; s <= best + 1; ++s)
      for (uint32_t slot = 0; slot < next->segments[s]->size(); ++slot)
        if (!next->IsHidden(s, slot)) merged.AddFrom(*next->segments[s], slot);
    next->segments[best] = merged.Build(options_.segment);
    next->hidden[best] = nullptr;
    next->segments.erase(next->segments.begin() + best + 1);
    next->hidden.erase(next->hidden.begin() + best + 1);
  }
  return next;
}

}  // namespace textile::query
