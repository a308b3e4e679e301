#include "query/service/serving_catalogue.h"

#include <cstdlib>
#include <fstream>
#include <unistd.h>

namespace textile::query {
namespace fs = std::filesystem;

int64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  int64_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * int64_t(sysconf(_SC_PAGESIZE));
}

int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

ServingCatalogue::ServingCatalogue(ServingOptions options) : options_(std::move(options)) {
  secondary_dir_ = options_.secondary_dir;
  if (secondary_dir_.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "textile-query-secondary-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw store::StoreError("cannot create a secondary directory");
    secondary_dir_ = tmpl;
    remove_secondary_ = true;
  }
  store::StoreOptions store_options;
  store_options.secondary_dir = secondary_dir_;
  store_ = store::FeatureStore::Open(options_.db, store_options);
  loader_ = std::make_unique<CatalogueLoader>(*store_, options_.catalogue);
}

ServingCatalogue::~ServingCatalogue() {
  store_.reset();
  if (remove_secondary_) {
    std::error_code ec;
    fs::remove_all(secondary_dir_, ec);
  }
}

std::shared_ptr<Snapshot> ServingCatalogue::Prepare(bool* changed) {
  const auto start = std::chrono::steady_clock::now();
  const auto current = Current();
  auto next = loader_->Update(current, changed);
  if (next) next->ranking = ReadRanking(*next);
  if (!current)
    load_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return next;
}

void ServingCatalogue::Publish(std::shared_ptr<const Snapshot> snapshot) {
  std::lock_guard<std::mutex> lock(mutex_);
  current_ = std::move(snapshot);
}

std::shared_ptr<const Snapshot> ServingCatalogue::Current() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return current_;
}

std::shared_ptr<const CatalogueRanking> ServingCatalogue::ReadRanking(
    const Snapshot& snapshot) const {
  const auto text = store_->GetSetting(std::string(store::kRankingKey));
  if (!text) return nullptr;
  try {
    auto ranking = std::make_shared<CatalogueRanking>(ParseCatalogueRanking(*text));
    // Only loaded tables can rank (learn-fusion fits on the tables a default service loads;
    // one started with --tables may lack some).
    const auto layouts = snapshot.Layouts();
    for (const FusionEntry& e : ranking->entries)
      if (!layouts.count(KeyOf(e)))
        throw std::invalid_argument("table " + KeyOf(e).ToString() + " is not loaded");
    return ranking;
  } catch (const std::exception& e) {
    if (options_.catalogue.log)
      options_.catalogue.log(std::string("the catalogue's default ranking is ignored: ") + e.what());
    return nullptr;
  }
}

uint64_t ServingCatalogue::CatchUp() {
  store_->TryCatchUpWithPrimary();
  last_catch_up_unix_ms_ = UnixMs();
  ++catch_ups_;
  return store_->LatestSequence();
}

CatalogueInfo ServingCatalogue::LocalInfo() const {
  CatalogueInfo info;
  const auto snapshot = Current();
  if (!snapshot) return info;
  const auto rows = snapshot->TableRows();
  const auto bytes = snapshot->TableBytes();
  for (const auto& [key, layout] : snapshot->Layouts()) {
    TableInfo& t = info.tables[key];
    t.rows = int64_t(rows.count(key) ? rows.at(key) : 0);
    t.dims = layout->dims();
    t.directional = layout->directional();
    t.bytes = int64_t(bytes.count(key) ? bytes.at(key) : 0);
  }
  info.scales = snapshot->scales;
  info.ranking = snapshot->ranking;
  info.sequence = snapshot->sequence;
  info.samples = int64_t(snapshot->Samples());
  info.segments = int(snapshot->segments.size());
  info.load_s = load_s_;
  info.resident_bytes = ResidentBytes();
  info.memory_bytes = int64_t(snapshot->MemoryBytes());
  info.last_catch_up_unix_ms = last_catch_up_unix_ms_;
  info.catch_ups = catch_ups_;
  return info;
}

}  // namespace textile::query
