#include "indexer/index/index_job.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "indexer/core/check_option.h"
#include "indexer/core/progress_reporter.h"
#include "indexer/core/sample_error.h"
#include "indexer/core/timing.h"
#include "indexer/index/idle_wait.h"
#include "indexer/index/remote_compaction.h"
#include "indexer/index/work_queue.h"
#include "indexer/io/catalogue.h"
#include "indexer/photometric/distributed_reconstruct.h"
#include "indexer/photometric/reconstruct_error.h"
#include "indexer/store/feature_store.h"
#include "indexer/store/rocksdb_options.h"
#include "indexer/store/schema.h"
#include "indexer/store/sst_batch.h"

namespace textile::index {

void JobOptions::Check() const {
  const char* o = "JobOptions";
  CheckOption(!manifest.empty(), o, "manifest", manifest, "a manifest file");
  CheckOption(!db.empty(), o, "db", db, "a store directory");
  CheckOption(
      coordinator_works == "auto" || coordinator_works == "yes" || coordinator_works == "no", o,
      "coordinator_works", coordinator_works, "auto, yes or no");
  CheckOption(prefetch >= 1 && prefetch <= 64, o, "prefetch", prefetch, "1 to 64");
  CheckOption(write_path == "auto" || write_path == "batch" || write_path == "sst", o, "write_path",
              write_path, "auto, batch or sst");
  CheckOption(chunk >= 1, o, "chunk", chunk, "at least 1");
  CheckOption(batch_bytes >= 1, o, "batch_bytes", batch_bytes, "at least 1");
  CheckOption(compactions == "workers" || compactions == "writer", o, "compactions", compactions,
              "workers or writer");
  CheckOption(progress_interval_s > 0, o, "progress_interval_s", progress_interval_s,
              "more than 0");
  CheckOption(index.mpi_fft_threshold >= 0, o, "index.mpi_fft_threshold", index.mpi_fft_threshold,
              "0 (never) or more");
}
namespace fs = std::filesystem;
using nlohmann::json;
namespace {


std::string MakeJobId() {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", std::gmtime(&now));
  return std::string(stamp) + "-" + std::to_string(getpid());
}

// The collectives between the job's phases wait without spinning (idle_wait.h): the other ranks
// wait there while rank 0 opens the store or finishes its share.
void BcastString(std::string* s, MPI_Comm comm) {
  uint64_t n = s->size();
  BcastIdle(&n, 1, MPI_UINT64_T, 0, comm);
  s->resize(n);
  BcastIdle(s->data(), static_cast<int>(n), MPI_CHAR, 0, comm);
}

// Every rank's flag, AND-ed.
bool AllOk(bool ok, MPI_Comm comm) {
  int mine = ok, all = 0;
  AllreduceIdle(&mine, &all, 1, MPI_INT, MPI_MIN, comm);
  return all != 0;
}

json StagesJson(const StageTimes& t, int64_t samples) {
  json out = json::object();
  const double n = samples > 0 ? static_cast<double>(samples) : 1.0;
  for (int i = 0; i < kNumStages; ++i)
    out[std::string(kStageNames[i])] = {{"total_ms", t.wall_ms[i]},
                                        {"per_sample_ms", samples > 0 ? t.wall_ms[i] / n : 0.0},
                                        {"cpu_total_ms", t.cpu_ms[i]},
                                        {"cpu_per_sample_ms", samples > 0 ? t.cpu_ms[i] / n : 0.0}};
  return out;
}

// Rank 0's side of the job: the store and all bookkeeping.
class Writer {
 public:
  Writer(store::FeatureStore* store, const io::Catalogue* catalogue, const JobOptions* options,
         const std::string& job_id, std::set<std::string> errored, json job)
      : store_(store), catalogue_(catalogue), options_(options), job_id_(job_id),
        errored_(std::move(errored)), job_(std::move(job)),
        progress_("textile-index", static_cast<int64_t>(catalogue->entries.size()), stderr,
                  std::chrono::milliseconds(static_cast<int>(options->progress_interval_s * 1000))) {}

  void Fail(const io::CatalogueEntry& entry, const std::string& stage, const std::string& cause) {
    store_->PutError({store::SampleErrorKey(entry.id), entry.id, stage, cause, UnixMs(), job_id_});
    errored_.insert(entry.id);
    failures_.push_back({{"id", entry.id}, {"line", entry.line}, {"stage", stage}, {"cause", cause}});
    spdlog::warn("sample '{}' failed at {}: {}", entry.id, stage, cause);
  }

  // The batch path (and the collective pass): one WriteBatch per sample.
  void Commit(const io::CatalogueEntry& entry, store::SampleRecords records, StageTimes* times) {
    StageClock clock;
    store_->Commit(std::move(records));
    times->Add(Stage::kStore, clock);
    commit_ms_ += clock.wall_ms();
    errored_.erase(entry.id);
    ++indexed_;
  }

  // One work message. On the SST path its batches wait with the other ranks' until kIngestSamples
  // samples or kIngestAge have gathered (or the dynamic phase ends: IngestPending), and are then
  // ingested together: one IngestExternalFiles, its MANIFEST write and memtable check, for many
  // work messages (one ingest per message was measured as a large share of
  // rank 0's CPU per sample). A sample counts as done (progress, job record) once its batch is in.
  void OnMessage(const std::string& bytes) {
    WorkMessage m = WorkMessage::Parse(bytes);
    if (m.batches.empty() && m.store_fault.empty()) {  // the batch path; failures, skips
      for (WorkResult& r : m.results) OnResult(r, {}, {});
      return;
    }
    if (pending_.empty()) pending_since_ = SteadyClock::now();
    for (const auto& batch : m.batches) pending_samples_ += batch.sample_ids.size();
    const bool fault = !m.store_fault.empty();
    pending_.push_back(std::move(m));
    if (fault || pending_samples_ >= kIngestSamples) IngestPending();
  }

  // Ingests the waiting batches, then accounts for their messages' results. While the workers
  // run the compactions (DeferIngests) it waits instead when the features have as many level-0
  // files as RocksDB's slowdown trigger (rocksdb_options.cc): RocksDB's own stall would hold this
  // thread, which hands out the compaction that ends it (FeatureStore::Open).
  void IngestPending() {
    if (pending_.empty()) return;
    static const int kMaxLevel0Files =
        store::StoreColumnFamilyOptions(store::kFeaturesCf).level0_slowdown_writes_trigger;
    if (defer_ingests_ && store_->Level0Files(store::kFeaturesCf) >= kMaxLevel0Files) return;
    std::vector<WorkMessage> messages = std::move(pending_);
    pending_.clear();
    pending_samples_ = 0;
    std::vector<store::SstBatch> batches;
    for (WorkMessage& m : messages)
      for (store::SstBatch& batch : m.batches) batches.push_back(std::move(batch));
    std::set<std::string> ingested;
    std::map<std::string, std::string> refused;  // id -> why its batch was not ingested
    // All together; if that is refused for another cause than the store's disk (a malformed
    // file), each batch alone, so that only the samples of the bad one fail.
    if (!Ingest(batches, &ingested, nullptr))
      for (const store::SstBatch& batch : batches) Ingest({batch}, &ingested, &refused);
    // The batches written before a fault are in; the samples after it are not the samples'
    // failures, so none is recorded against them.
    for (const WorkMessage& m : messages)
      if (!m.store_fault.empty())
        throw store::StoreWriteError(
            "feature store " + options_->db.string() + ": rank " +
            std::to_string(m.results.empty() ? -1 : m.results.front().rank) +
            " could not write its SST batch: " + m.store_fault);
    for (WorkMessage& m : messages)
      for (WorkResult& r : m.results) OnResult(r, ingested, refused);
  }

  // A deferred sample after the collective pass; its times include the hash and first read.
  void Finish(const WorkResult& deferred, bool failed) {
    times_ += deferred.times;
    progress_.Add(failed, false);
  }

  // Progress on stderr and, at most once per interval, in the job's record, so that a killed
  // job's record says how far it got.
  void Tick() {
    if (!pending_.empty() && SteadyClock::now() - pending_since_ >= kIngestAge) IngestPending();
    progress_.MaybePrint();
    const auto now = SteadyClock::now();
    if (now - last_job_update_ < std::chrono::seconds(1)) return;
    last_job_update_ = now;
    job_["indexed"] = indexed_;
    job_["skipped"] = skipped_;
    job_["failed"] = failed();
    job_["updated_unix_ms"] = UnixMs();
    store_->PutJob(job_id_, job_.dump());
  }

  void DeferIngests(bool defer) { defer_ingests_ = defer; }
  bool pending() const { return !pending_.empty(); }
  ProgressReporter& progress() { return progress_; }
  std::vector<WorkResult>& deferred() { return deferred_; }
  json& job() { return job_; }

  json Summary(const io::Catalogue& catalogue, int ranks, int64_t pruned, double wall_s) const {
    const int64_t failed = static_cast<int64_t>(failures_.size());
    json issues = json::array();
    for (const auto& issue : catalogue.issues)
      issues.push_back({{"line", issue.line}, {"id", issue.sample}, {"cause", issue.cause}});
    StageTimes stages = times_;
    stages += ingest_times_;
    return json{
        {"job", job_id_},
        {"ranks", ranks},
        {"manifest", catalogue.manifest.string()},
        {"db", options_->db.string()},
        {"catalogue_entries", catalogue.entries.size()},
        {"indexed", indexed_},
        {"skipped", skipped_},
        {"failed", failed},
        {"manifest_errors", issues.size()},
        {"pruned", pruned},
        {"deferred_to_mpi_fft", deferred_.size()},
        {"wall_s", wall_s},
        {"indexed_per_s", wall_s > 0 ? indexed_ / wall_s : 0.0},
        {"processed_per_s", wall_s > 0 ? (indexed_ + failed) / wall_s : 0.0},
        {"commit_ms_per_sample", indexed_ > 0 ? commit_ms_ / indexed_ : 0.0},
        {"sst_batches", batches_},
        {"ingests", ingests_},
        {"ingest_ms_per_batch", batches_ > 0 ? ingest_times_.wall(Stage::kStore) / batches_ : 0.0},
        {"ingest_ms_per_ingest", ingests_ > 0 ? ingest_times_.wall(Stage::kStore) / ingests_ : 0.0},
        {"sst_bytes", ingested_bytes_},
        {"stages", StagesJson(stages, indexed_ + failed)},
        {"failures", failures_},
        {"manifest_issues", issues},
    };
  }

  int64_t failed() const { return static_cast<int64_t>(failures_.size()); }

 private:
  // Waiting SST batches: at most this many samples, or this long since the first arrived.
  static constexpr size_t kIngestSamples = 1024;
  static constexpr auto kIngestAge = std::chrono::milliseconds(500);

  // One IngestExternalFiles for `batches`. False, with each sample's cause in `refused` when
  // given, if the store refused them for a cause of theirs; a store fault throws.
  bool Ingest(const std::vector<store::SstBatch>& batches, std::set<std::string>* ingested,
              std::map<std::string, std::string>* refused) {
    StageClock clock;
    std::vector<std::string> clear;
    for (const auto& batch : batches)
      for (const auto& id : batch.sample_ids)
        if (errored_.count(id)) clear.push_back(id);
    bool ok = true;
    try {
      store_->Ingest(batches, clear);
      for (const auto& id : clear) errored_.erase(id);
      for (const auto& batch : batches) {
        ingested->insert(batch.sample_ids.begin(), batch.sample_ids.end());
        ingested_bytes_ += batch.bytes;
      }
      batches_ += static_cast<int64_t>(batches.size());
      ++ingests_;
    } catch (const store::StoreWriteError&) {
      throw;  // the store's disk, not the samples: the job stops (RunIndexJob)
    } catch (const std::exception& e) {
      ok = false;
      if (refused)
        for (const auto& batch : batches)
          for (const auto& id : batch.sample_ids) (*refused)[id] = e.what();
    }
    ingest_times_.Add(Stage::kStore, clock);
    commit_ms_ += clock.wall_ms();
    return ok;
  }

  void OnResult(WorkResult& r, const std::set<std::string>& ingested,
                const std::map<std::string, std::string>& refused) {
    if (r.index < 0 || r.index >= static_cast<int64_t>(catalogue_->entries.size()))
      throw std::runtime_error("work message names catalogue entry " + std::to_string(r.index));
    const io::CatalogueEntry& entry = catalogue_->entries[r.index];
    bool failed = false, skipped = false;
    switch (r.status) {
      case WorkStatus::kIndexed:
        if (!r.records.empty()) {
          try {
            Commit(entry, store::SampleRecords::Parse(r.records), &r.times);
          } catch (const store::StoreWriteError&) {
            throw;  // the store's fault, not the sample's: the job stops (RunIndexJob)
          } catch (const std::exception& e) {
            Fail(entry, "store", e.what());
            failed = true;
          }
        } else if (ingested.count(entry.id)) {
          ++indexed_;
        } else {
          auto it = refused.find(entry.id);
          Fail(entry, "store", it != refused.end() ? it->second : "records missing from the message");
          failed = true;
        }
        break;
      case WorkStatus::kSkipped:
        ++skipped_;
        skipped = true;
        break;
      case WorkStatus::kFailed:
        Fail(entry, r.stage, r.cause);
        failed = true;
        break;
      case WorkStatus::kDeferred:
        deferred_.push_back(r);
        return;  // timed and counted when the collective pass finishes it
    }
    times_ += r.times;
    progress_.Add(failed, skipped);
  }

  store::FeatureStore* store_;
  const io::Catalogue* catalogue_;
  const JobOptions* options_;
  std::string job_id_;
  std::set<std::string> errored_;  // ids with a record in the errors column family
  json job_;
  ProgressReporter progress_;
  StageTimes times_, ingest_times_;
  double commit_ms_ = 0;
  int64_t indexed_ = 0, skipped_ = 0, batches_ = 0, ingests_ = 0;
  uint64_t ingested_bytes_ = 0;
  std::vector<WorkResult> deferred_;
  std::vector<WorkMessage> pending_;  // work messages whose batches wait for their ingest
  size_t pending_samples_ = 0;
  bool defer_ingests_ = false;
  SteadyClock::time_point pending_since_;
  json failures_ = json::array();
  SteadyClock::time_point last_job_update_ = SteadyClock::now();
};

// One rank's SST batches: the records of the samples it indexes, written under the store's
// staging directory (a shared file system on a cluster) a batch at a time.
class BatchWriter {
 public:
  BatchWriter(const JobOptions& options, const std::string& job_id, int rank)
      : writer_(store::StagingDir(options.db), job_id + "-r" + std::to_string(rank)),
        batch_bytes_(options.batch_bytes) {}

  void Add(store::SampleRecords records, bool replaces, std::vector<store::SstBatch>* out) {
    writer_.Add(std::move(records), replaces);
    if (writer_.bytes() >= batch_bytes_) out->push_back(writer_.Finish());
  }
  void Finish(std::vector<store::SstBatch>* out) {
    if (writer_.samples() > 0) out->push_back(writer_.Finish());
  }

 private:
  store::SstBatchWriter writer_;
  uint64_t batch_bytes_;
};

}  // namespace

WritePath ChooseWritePath(const std::string& asked, int64_t entries) {
  if (asked == "batch") return WritePath::kBatch;
  if (asked == "sst") return WritePath::kSst;
  if (asked != "auto") throw std::invalid_argument("unknown write path '" + asked + "'");
  // docs/indexing.md, "Write paths": the SST path measured faster from 1 rank and 8 samples of
  // 256 x 256 on (store CPU 6 vs 20 ms per sample, the job 10-20 % shorter); the single writer
  // is kept for the one-sample job, where a batch of SST files and an ingest buy nothing.
  return entries >= 2 ? WritePath::kSst : WritePath::kBatch;
}

namespace {

// One run of the job on one rank, in its phases (RunIndexJob): the manifest, the store, the
// resume state, the dynamic distribution of the catalogue, the collective pass of the big
// samples, and the summary. A phase that fails returns false after the cause is logged; `fatal`
// carries a cause to every rank's check (AllOk).
class IndexJob {
 public:
  IndexJob(const JobOptions& options, MPI_Comm comm) : options_(options), comm_(comm) {
    MPI_Comm_rank(comm, &rank_);
    MPI_Comm_size(comm, &size_);
  }

  int Run() {
    if (!ReadManifest() || !OpenStore()) return kExitFatal;
    StartJob();
    if (!Resume()) return kExitFatal;
    Distribute();
    if (Stopped("while indexing")) return kExitFatal;
    if (!RunCollectivePass()) return kExitFatal;
    return Finish();
  }

 private:
  // Every rank reads the manifest itself (it lives on the shared file system with the samples).
  bool ReadManifest() {
    try {
      catalogue_ = io::ReadCatalogue(options_.manifest, {options_.root, options_.allow_outside_root});
    } catch (const std::exception& e) {
      fatal_ = e.what();
    }
    if (!AllOk(fatal_.empty(), comm_)) {
      if (rank_ == 0)
        spdlog::error("{}", fatal_.empty() ? "a rank could not read the manifest" : fatal_);
      return false;
    }
    sst_ = ChooseWritePath(options_.write_path, static_cast<int64_t>(catalogue_.entries.size())) ==
           WritePath::kSst;
    if (options_.compactions != "workers" && options_.compactions != "writer") {
      if (rank_ == 0)
        spdlog::error("unknown --compactions '{}' (workers or writer)", options_.compactions);
      return false;
    }
    remote_compactions_ = sst_ && size_ > 1 && options_.compactions == "workers";
    return true;
  }

  // Rank 0 opens the store (with the compaction queue the workers serve) and clears what a
  // killed job left to ingest: never ingested, so never counted as done.
  bool OpenStore() {
    if (rank_ == 0) {
      try {
        store::StoreOptions store_options;
        store_options.sync = options_.sync;
        if (remote_compactions_) {
          compactions_ = std::make_shared<store::CompactionQueue>();
          store_options.compaction_service = compactions_;
        }
        store_ = store::FeatureStore::Open(options_.db, store_options);
        std::error_code ec;
        fs::remove_all(store::StagingDir(options_.db), ec);
        if (ec)
          throw std::runtime_error("cannot clear " + store::StagingDir(options_.db).string() + ": " +
                                   ec.message());
      } catch (const std::exception& e) {
        fatal_ = e.what();
      }
    }
    if (!AllOk(fatal_.empty(), comm_)) {
      if (rank_ == 0) spdlog::error("{}", fatal_);
      return false;
    }
    if (rank_ == 0 && store_->upgraded_from())
      spdlog::warn("store {} had schema version {} (content hashes of another kind): upgraded to "
                   "version {}; every sample is re-indexed",
                   options_.db.string(), store_->upgraded_from(), store::kSchemaVersion);
    return true;
  }

  void StartJob() {
    job_id_ = rank_ == 0 ? MakeJobId() : "";
    BcastString(&job_id_, comm_);
    index_options_ = options_.index;
    index_options_.job_id = job_id_;
  }

  // A store fault (StoreWriteError: disk full, read-only, I/O error; corruption) stops the job on
  // every rank with the cause; what was committed before stays, and a rerun resumes from it.
  bool Stopped(const std::string& when) {
    if (AllOk(fatal_.empty(), comm_)) return false;
    if (rank_ == 0)
      spdlog::error("job {} stopped {}: {}; samples committed before are kept, and a rerun after "
                    "the fault is removed resumes from them",
                    job_id_, when, fatal_);
    return true;
  }

  // Rank 0 records the job, the manifest's errors and the pruning; every rank gets the stored
  // samples' content hashes (what is already indexed).
  bool Resume() {
    std::string known_text;
    if (rank_ == 0) try {
      RecordJobStart();
      RecordManifestErrors();
      if (options_.prune) Prune();
      // An upgraded store's hashes are of another kind: its samples are known (their old
      // records get replaced) but none matches.
      std::ostringstream known;
      for (const auto& [id, hash] : store_->SampleHashes())
        known << id << '\t' << (store_->upgraded_from() ? "" : hash) << '\n';
      known_text = known.str();
      for (const auto& error : store_->ListErrors())
        if (!error.sample.empty() && error.key == store::SampleErrorKey(error.sample))
          errored_.insert(error.sample);
    } catch (const store::StoreError& e) {
      fatal_ = e.what();
    }
    if (Stopped("before indexing")) return false;
    BcastString(&known_text, comm_);
    std::istringstream in(known_text);
    std::string line;
    while (std::getline(in, line)) {
      const auto tab = line.rfind('\t');
      if (tab != std::string::npos) known_[line.substr(0, tab)] = line.substr(tab + 1);
    }
    return true;
  }

  void RecordJobStart() {
    if (auto last = store_->GetJob("last")) {
      if (auto previous = store_->GetJob(*last)) {
        if (store::JobState(*previous) == "running") {  // then an object (JobState)
          auto j = json::parse(*previous);
          spdlog::warn("job {} did not finish (killed?); resuming from what it committed", *last);
          j["state"] = "interrupted";
          store_->PutJob(*last, j.dump());
        }
      }
    }
    job_ = json{{"state", "running"}, {"started_unix_ms", UnixMs()}, {"ranks", size_},
                {"manifest", catalogue_.manifest.string()}, {"entries", catalogue_.entries.size()},
                {"options", OptionsFingerprint(index_options_)}, {"force", index_options_.force},
                {"write_path", sst_ ? "sst" : "batch"}};
    store_->PutJob(job_id_, job_.dump());
    store_->PutJob("last", job_id_);
  }

  // Manifest errors describe the current manifest only: replace the previous job's.
  void RecordManifestErrors() {
    store_->DeleteErrorsWithPrefix(std::string(store::kManifestErrorPrefix));
    for (const auto& issue : catalogue_.issues) {
      const std::string key = issue.sample_error ? store::SampleErrorKey(issue.sample)
                                                 : store::ManifestErrorKey(issue.line);
      store_->PutError({key, issue.sample, issue.sample_error ? "catalogue" : "manifest",
                        "line " + std::to_string(issue.line) + ": " + issue.cause, UnixMs(),
                        job_id_});
      spdlog::warn("manifest line {}: {}", issue.line, issue.cause);
    }
  }

  void Prune() {
    std::set<std::string> named;
    for (const auto& e : catalogue_.entries) named.insert(e.id);
    for (const auto& issue : catalogue_.issues)
      if (!issue.sample.empty()) named.insert(issue.sample);
    for (const auto& [id, hash] : store_->SampleHashes())
      if (!named.count(id)) store_->DeleteSample(id), ++pruned_;
    for (const auto& error : store_->ListErrors())
      if (error.key.starts_with("sample/") && !named.count(error.key.substr(7)))
        store_->DeleteErrorsWithPrefix(error.key);
    if (pruned_) spdlog::info("pruned {} samples no longer in the catalogue", pruned_);
  }

  // Dynamic phase: chunks of the catalogue to whichever rank asks (work_queue.h).
  void Distribute() {
    queue_.prefetch = options_.prefetch;
    queue_.coordinator_works = options_.coordinator_works == "yes" ||
                               (options_.coordinator_works == "auto" && size_ <= 4) || size_ == 1;
    queue_.max_chunk = sst_ ? std::max<int64_t>(1, options_.chunk) : 1;
    // Each chunk is an SST batch, 3 files that its rank writes and rank 0 opens when it ingests
    // them (the ingests themselves are gathered: Writer::OnMessage): the guided tail stops at 4
    // samples, small enough that the ranks finish within ~4 samples' time of each other.
    queue_.min_chunk = sst_ ? std::min<int64_t>(4, queue_.max_chunk) : 1;
    const auto process = [this](int64_t begin, int64_t end) { return ProcessChunk(begin, end); };
    // The workers stay until the last batches are in and the store has no compaction left to run.
    SideJobs side = RemoteCompactions(compactions_.get(), options_.db, job_id_);
    bool settling = false;
    side.settle = [&] {
      writer_->IngestPending();
      const bool settled = !writer_->pending() && !store_->CompactionsPending();
      if (!settled && !settling)
        spdlog::info("every sample is in; waiting for the store's compactions on the workers");
      settling = true;
      return settled;
    };
    const SideJobs* side_jobs = remote_compactions_ ? &side : nullptr;
    if (rank_ != 0) {
      RunWorker(comm_, queue_, process, side_jobs);
      return;
    }
    writer_ = std::make_unique<Writer>(store_.get(), &catalogue_, &options_, job_id_,
                                       std::move(errored_), job_);
    spdlog::info("job {}: {} samples on {} ranks (rank 0 {}), {} write path", job_id_,
                 catalogue_.entries.size(), size_,
                 queue_.coordinator_works ? "coordinates and indexes" : "coordinates",
                 sst_ ? "SST batch + ingest" : "one WriteBatch per sample on rank 0");
    writer_->DeferIngests(remote_compactions_);
    const double cpu_start = ProcessCpuMs(), thread_cpu_start = ThreadCpuMs();
    const auto dynamic_start = SteadyClock::now();
    try {
      RunCoordinator(static_cast<int64_t>(catalogue_.entries.size()), comm_, queue_, process,
                     [&](std::string bytes) { writer_->OnMessage(bytes); },
                     [&] { writer_->Tick(); }, side_jobs);
      writer_->DeferIngests(false);  // the compactions are rank 0's again
      writer_->IngestPending();
      // So that the CPU below has every compaction the job's writes caused, on either path.
      store_->WaitForCompactions();
    } catch (const store::StoreError& e) {
      fatal_ = e.what();
    }
    coordinator_cpu_ms_ = ProcessCpuMs() - cpu_start;
    coordinator_thread_cpu_ms_ = ThreadCpuMs() - thread_cpu_start;
    dynamic_wall_s_ = MsSince(dynamic_start) / 1000.0;
  }

  // One chunk of the catalogue on this rank (the one thread that indexes here): each sample
  // indexed, its records serialised (batch path) or added to this rank's SST batch.
  std::string ProcessChunk(int64_t begin, int64_t end) {
    WorkMessage message;
    std::string sst_error;
    for (int64_t index = begin; index < end; ++index) {
      const io::CatalogueEntry& entry = catalogue_.entries[index];
      store::SampleRecords records;
      WorkResult r = IndexSample(entry, index, index_options_, known_, &records);
      r.rank = rank_;
      if (r.status == WorkStatus::kIndexed) {
        StageClock clock;
        if (!sst_) {
          r.records = records.Serialize();
        } else if (sst_error.empty()) {
          try {
            if (!batches_) batches_ = std::make_unique<BatchWriter>(options_, job_id_, rank_);
            batches_->Add(std::move(records), known_.count(entry.id) > 0, &message.batches);
          } catch (const std::exception& e) {
            sst_error = e.what();
            batches_.reset();
          }
        }
        r.times.Add(Stage::kStore, clock);
      }
      message.results.push_back(std::move(r));
    }
    if (sst_) FinishBatches(&message, &sst_error);
    return message.Serialize();
  }

  // The chunk's SST batch closed; samples whose batch could not be written fail at the store
  // stage, the rest stand.
  void FinishBatches(WorkMessage* message, std::string* sst_error) {
    StageClock clock;
    try {
      if (batches_) batches_->Finish(&message->batches);
    } catch (const std::exception& e) {
      *sst_error = e.what();
      batches_.reset();
    }
    if (!message->results.empty()) message->results.back().times.Add(Stage::kStore, clock);
    message->store_fault = *sst_error;
    std::set<std::string> written;
    for (const auto& batch : message->batches)
      written.insert(batch.sample_ids.begin(), batch.sample_ids.end());
    for (WorkResult& r : message->results)
      if (r.status == WorkStatus::kIndexed && !written.count(catalogue_.entries[r.index].id)) {
        r.status = WorkStatus::kFailed;
        r.stage = "store";
        r.cause = "SST batch not written: " + *sst_error;
      }
  }

  // Collective phase: samples above --mpi-fft-threshold, all ranks on one sample at a time.
  bool RunCollectivePass() {
    std::vector<int64_t> big;
    if (rank_ == 0)
      for (const auto& r : writer_->deferred()) big.push_back(r.index);
    uint64_t num_big = big.size();
    BcastIdle(&num_big, 1, MPI_UINT64_T, 0, comm_);
    big.resize(num_big);
    BcastIdle(big.data(), static_cast<int>(num_big), MPI_INT64_T, 0, comm_);
    for (uint64_t k = 0; k < num_big; ++k) {
      WorkResult r = rank_ == 0 ? writer_->deferred()[k] : WorkResult{};
      bool failed = false;
      try {  // a store fault, also one from Fail's error record, stops the job
        failed = !IndexBigSample(catalogue_.entries[big[k]], &r);
      } catch (const store::StoreWriteError& e) {
        fatal_ = e.what();
      }
      if (Stopped("in the collective pass")) return false;
      if (rank_ == 0) {
        writer_->Finish(r, failed);
        writer_->Tick();
      }
    }
    return true;
  }

  // One big sample reconstructed by every rank together; rank 0 featurises and commits it.
  // False when the sample failed (recorded by rank 0); a store fault throws StoreWriteError.
  bool IndexBigSample(const io::CatalogueEntry& entry, WorkResult* r) {
    std::string stage = "reconstruct";
    try {
      photometric::ReconstructReport report;
      PhotometricSample sample;
      const StageClock clock;
      Surface surface = photometric::DistributedReconstruct(
          entry.path, entry.id, index_options_.reconstruct, comm_, &report, &sample);
      if (rank_ == 0) {
        r->times.Add(Stage::kSolve, report.solve_ms, report.solve_cpu_ms);
        r->times.Add(Stage::kIntegrate, std::max(0.0, clock.wall_ms() - report.solve_ms),
                     std::max(0.0, clock.cpu_ms() - report.solve_cpu_ms));
        stage = "features";
        auto records = BuildRecords(entry, sample, surface, report, r->content_hash,
                                    index_options_, &r->times);
        stage = "store";
        writer_->Commit(entry, std::move(records), &r->times);
      }
      return true;
    } catch (const photometric::ReconstructError& e) {
      // The sample changed on disk since the dynamic pass read it, or cannot be reconstructed.
      const bool unreadable = e.failure() == photometric::ReconstructFailure::kUnreadable;
      if (rank_ == 0) writer_->Fail(entry, unreadable ? "read" : stage, e.cause());
    } catch (const SampleError& e) {
      if (rank_ == 0) writer_->Fail(entry, stage, e.cause());
    } catch (const store::StoreWriteError&) {
      throw;
    } catch (const std::exception& e) {
      if (rank_ == 0) writer_->Fail(entry, stage, e.what());
    }
    return false;
  }

  // The job's CPU over every rank, its summary (stdout, --summary) and job record; the exit
  // status, the same on every rank.
  int Finish() {
    // CPU seconds of every rank (user + system), to tell a slow job from a starved one.
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    double cpu_s = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
                   usage.ru_stime.tv_usec * 1e-6;
    double total_cpu_s = 0;
    ReduceIdle(&cpu_s, &total_cpu_s, 1, MPI_DOUBLE, MPI_SUM, 0, comm_);
    int exit_code = kExitOk;
    if (rank_ == 0) try {
      exit_code = WriteSummary(total_cpu_s);
    } catch (const store::StoreError& e) {
      spdlog::error("job {} stopped while finishing: {}; samples committed before are kept, and "
                    "a rerun after the fault is removed resumes from them",
                    job_id_, e.what());
      exit_code = kExitFatal;
    }
    BcastIdle(&exit_code, 1, MPI_INT, 0, comm_);
    if (rank_ == 0 && sst_) {
      // The store closed, nothing is left in staging/ but the workers' compaction directories
      // (their outputs moved into the store).
      store_.reset();
      std::error_code ignored;
      fs::remove_all(store::StagingDir(options_.db), ignored);
    }
    return exit_code;
  }

  int WriteSummary(double total_cpu_s) {
    writer_->progress().PrintNow();
    store_->Flush();
    const double wall_s = MsSince(job_start_) / 1000.0;
    json summary = writer_->Summary(catalogue_, size_, pruned_, wall_s);
    summary["write_path"] = sst_ ? "sst" : "batch";
    summary["chunk"] = queue_.max_chunk;
    summary["cpu_s"] = total_cpu_s;
    const int64_t processed = summary["indexed"].get<int64_t>() + writer_->failed();
    summary["cpu_ms_per_sample"] = processed > 0 ? total_cpu_s * 1000 / processed : 0.0;
    // With --coordinator-works no, what rank 0 spends per sample on messages, bookkeeping and the
    // store (RocksDB's background threads included): 1000 / it is the job's ceiling in samples/s
    // however many ranks index (textile-index-bench, "ceiling").
    // wall_s less this: the store's opening, the resume check, the collective pass, the final
    // flush (textile-index-bench prints both rates).
    summary["dynamic_wall_s"] = dynamic_wall_s_;
    summary["coordinator_cpu_ms_per_sample"] =
        processed > 0 ? coordinator_cpu_ms_ / static_cast<double>(processed) : 0.0;
    // Its main thread alone (messages, bookkeeping, ingests or commits); the rest is RocksDB's
    // background flushes and compactions, which run beside it on other cores.
    summary["coordinator_thread_cpu_ms_per_sample"] =
        processed > 0 ? coordinator_thread_cpu_ms_ / static_cast<double>(processed) : 0.0;
    // Compactions run by the workers, and those that were started after the dynamic phase or
    // failed there and so ran on rank 0 (remote_compaction.h); 0 and 0 when RocksDB ran them all.
    summary["compactions_on_workers"] = compactions_ ? compactions_->remote() : 0;
    summary["compactions_on_writer"] = compactions_ ? compactions_->local() : 0;
    summary["schema_version"] = store_->schema_version();
    summary["upgraded_from_schema"] = store_->upgraded_from();
    summary["store_bytes"] = store_->DiskBytes();
    summary["store_samples"] = store_->SampleHashes().size();
    const bool any_failed = writer_->failed() > 0 || !catalogue_.issues.empty();
    json& job = writer_->job();
    job["state"] = "complete";
    job["finished_unix_ms"] = UnixMs();
    for (const char* key : {"indexed", "skipped", "failed", "pruned", "wall_s"}) job[key] = summary[key];
    store_->PutJob(job_id_, job.dump());
    store_->Flush();
    const std::string text = summary.dump(2);
    std::cout << text << std::endl;
    if (!options_.summary.empty()) {
      std::ofstream out(options_.summary);
      out << text << "\n";
      if (!out) spdlog::error("cannot write summary {}", options_.summary.string());
    }
    return any_failed ? kExitSampleFailures : kExitOk;
  }

  const JobOptions& options_;
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  const SteadyClock::time_point job_start_ = SteadyClock::now();
  io::Catalogue catalogue_;
  bool sst_ = false;
  bool remote_compactions_ = false;
  std::string fatal_;
  std::shared_ptr<store::CompactionQueue> compactions_;  // rank 0's, with remote_compactions_
  std::unique_ptr<store::FeatureStore> store_;           // rank 0's
  std::string job_id_;
  IndexOptions index_options_;
  int64_t pruned_ = 0;
  std::set<std::string> errored_;
  json job_;
  std::map<std::string, std::string> known_;  // stored id -> content hash
  WorkQueueOptions queue_;
  std::unique_ptr<BatchWriter> batches_;  // used by the one thread of this rank that indexes
  std::unique_ptr<Writer> writer_;        // rank 0's
  double coordinator_cpu_ms_ = 0;         // rank 0's process CPU in the dynamic phase
  double coordinator_thread_cpu_ms_ = 0;  // of which its main thread's (the serial part)
  double dynamic_wall_s_ = 0;             // and its wall time
};

}  // namespace

int RunIndexJob(const JobOptions& options, MPI_Comm comm) { return IndexJob(options, comm).Run(); }

}  // namespace textile::index
