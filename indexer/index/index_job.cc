#include "indexer/index/index_job.h"
#include "indexer/core/timing.h"

#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "indexer/core/progress_reporter.h"
#include "indexer/core/sample_error.h"
#include "indexer/io/catalogue.h"
#include "indexer/photometric/distributed_reconstruct.h"
#include "indexer/photometric/reconstruct_error.h"
#include "indexer/index/work_queue.h"
#include "indexer/store/feature_store.h"
#include "indexer/store/schema.h"

namespace textile::index {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {


std::string MakeJobId() {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", std::gmtime(&now));
  return std::string(stamp) + "-" + std::to_string(getpid());
}

void BcastString(std::string* s, MPI_Comm comm) {
  uint64_t n = s->size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, comm);
  s->resize(n);
  MPI_Bcast(s->data(), static_cast<int>(n), MPI_CHAR, 0, comm);
}

// Every rank's flag, AND-ed.
bool AllOk(bool ok, MPI_Comm comm) {
  int mine = ok, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, comm);
  return all != 0;
}

json StagesJson(const StageTimes& t, int64_t samples) {
  auto stage = [&](double ms) {
    return json{{"total_ms", ms}, {"per_sample_ms", samples > 0 ? ms / samples : 0.0}};
  };
  return json{{"hash", stage(t.hash_ms)},         {"read", stage(t.read_ms)},
              {"solve", stage(t.solve_ms)},       {"integrate", stage(t.integrate_ms)},
              {"features", stage(t.features_ms)}, {"store", stage(t.store_ms)}};
}

// Rank 0's side of the job: the store and all bookkeeping.
class Writer {
 public:
  Writer(store::FeatureStore* store, const io::Catalogue* catalogue, const JobOptions* options,
         const std::string& job_id)
      : store_(store), catalogue_(catalogue), options_(options), job_id_(job_id),
        progress_("textile-index", static_cast<int64_t>(catalogue->entries.size()), stderr,
                  std::chrono::milliseconds(static_cast<int>(options->progress_interval_s * 1000))) {}

  void Fail(const io::CatalogueEntry& entry, const std::string& stage, const std::string& cause) {
    store_->PutError({store::SampleErrorKey(entry.id), entry.id, stage, cause, UnixMs(), job_id_});
    failures_.push_back({{"id", entry.id}, {"line", entry.line}, {"stage", stage}, {"cause", cause}});
    spdlog::warn("sample '{}' failed at {}: {}", entry.id, stage, cause);
  }

  void Commit(const io::CatalogueEntry& entry, store::SampleRecords records, StageTimes* times) {
    const auto start = SteadyClock::now();
    store_->Commit(std::move(records));
    const double ms = MsSince(start);
    times->store_ms += ms;
    commit_ms_ += ms;
    ++indexed_;
  }

  void OnResult(const std::string& bytes) {
    WorkResult r = WorkResult::Parse(bytes);
    const io::CatalogueEntry& entry = catalogue_->entries.at(r.index);
    bool failed = false, skipped = false;
    switch (r.status) {
      case WorkStatus::kIndexed:
        try {
          Commit(entry, store::SampleRecords::Parse(r.records), &r.times);
        } catch (const store::StoreWriteError&) {
          throw;  // the store's fault, not the sample's: the job stops (RunIndexJob)
        } catch (const std::exception& e) {
          Fail(entry, "store", e.what());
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

  // A deferred sample after the collective pass; its times include the hash and first read.
  void Finish(const WorkResult& deferred, bool failed) {
    times_ += deferred.times;
    progress_.Add(failed, false);
  }

  ProgressReporter& progress() { return progress_; }
  std::vector<WorkResult>& deferred() { return deferred_; }

  json Summary(const io::Catalogue& catalogue, int ranks, int64_t pruned, double wall_s) const {
    const int64_t failed = static_cast<int64_t>(failures_.size());
    json issues = json::array();
    for (const auto& issue : catalogue.issues)
      issues.push_back({{"line", issue.line}, {"id", issue.sample}, {"cause", issue.cause}});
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
        {"stages", StagesJson(times_, indexed_ + failed)},
        {"failures", failures_},
        {"manifest_issues", issues},
    };
  }

  int64_t failed() const { return static_cast<int64_t>(failures_.size()); }

 private:
  store::FeatureStore* store_;
  const io::Catalogue* catalogue_;
  const JobOptions* options_;
  std::string job_id_;
  ProgressReporter progress_;
  StageTimes times_;
  double commit_ms_ = 0;
  int64_t indexed_ = 0, skipped_ = 0;
  std::vector<WorkResult> deferred_;
  json failures_ = json::array();
};

}  // namespace

int RunIndexJob(const JobOptions& options, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const auto job_start = SteadyClock::now();

  // Every rank reads the manifest itself (it lives on the shared file system with the samples).
  io::Catalogue catalogue;
  std::string fatal;
  try {
    catalogue = io::ReadCatalogue(options.manifest, {options.root, options.allow_outside_root});
  } catch (const std::exception& e) {
    fatal = e.what();
  }
  if (!AllOk(fatal.empty(), comm)) {
    if (rank == 0) spdlog::error("{}", fatal.empty() ? "a rank could not read the manifest" : fatal);
    return kExitFatal;
  }

  std::unique_ptr<store::FeatureStore> store;
  if (rank == 0) {
    try {
      store::StoreOptions store_options;
      store_options.sync = options.sync;
      store = store::FeatureStore::Open(options.db, store_options);
    } catch (const std::exception& e) {
      fatal = e.what();
    }
  }
  if (!AllOk(fatal.empty(), comm)) {
    if (rank == 0) spdlog::error("{}", fatal);
    return kExitFatal;
  }

  std::string job_id = rank == 0 ? MakeJobId() : "";
  BcastString(&job_id, comm);
  IndexOptions index_options = options.index;
  index_options.job_id = job_id;

  // A store fault (StoreWriteError: disk full, read-only, I/O error; corruption) stops the job on
  // every rank with the cause; what was committed before stays, and a rerun resumes from it.
  auto stopped = [&](const std::string& when) {
    if (AllOk(fatal.empty(), comm)) return false;
    if (rank == 0)
      spdlog::error("job {} stopped {}: {}; samples committed before are kept, and a rerun after "
                    "the fault is removed resumes from them",
                    job_id, when, fatal);
    return true;
  };

  int64_t pruned = 0;
  std::string known_text;
  if (rank == 0) try {
    if (auto last = store->GetJob("last")) {
      if (auto previous = store->GetJob(*last)) {
        if (store::JobState(*previous) == "running") {  // then an object (JobState)
          auto j = json::parse(*previous);
          spdlog::warn("job {} did not finish (killed?); resuming from what it committed", *last);
          j["state"] = "interrupted";
          store->PutJob(*last, j.dump());
        }
      }
    }
    json job{{"state", "running"}, {"started_unix_ms", UnixMs()}, {"ranks", size},
             {"manifest", catalogue.manifest.string()}, {"entries", catalogue.entries.size()},
             {"options", OptionsFingerprint(index_options)}, {"force", index_options.force}};
    store->PutJob(job_id, job.dump());
    store->PutJob("last", job_id);

    // Manifest errors describe the current manifest only: replace the previous job's.
    store->DeleteErrorsWithPrefix(std::string(store::kManifestErrorPrefix));
    for (const auto& issue : catalogue.issues) {
      const std::string key = issue.sample_error ? store::SampleErrorKey(issue.sample)
                                                 : store::ManifestErrorKey(issue.line);
      store->PutError({key, issue.sample, issue.sample_error ? "catalogue" : "manifest",
                       "line " + std::to_string(issue.line) + ": " + issue.cause, UnixMs(), job_id});
      spdlog::warn("manifest line {}: {}", issue.line, issue.cause);
    }
    if (options.prune) {
      std::set<std::string> named;
      for (const auto& e : catalogue.entries) named.insert(e.id);
      for (const auto& issue : catalogue.issues)
        if (!issue.sample.empty()) named.insert(issue.sample);
      for (const auto& [id, hash] : store->SampleHashes())
        if (!named.count(id)) store->DeleteSample(id), ++pruned;
      for (const auto& error : store->ListErrors())
        if (error.key.starts_with("sample/") && !named.count(error.key.substr(7)))
          store->DeleteErrorsWithPrefix(error.key);
      if (pruned) spdlog::info("pruned {} samples no longer in the catalogue", pruned);
    }
    std::ostringstream known;
    for (const auto& [id, hash] : store->SampleHashes()) known << id << '\t' << hash << '\n';
    known_text = known.str();
  } catch (const store::StoreError& e) {
    fatal = e.what();
  }
  if (stopped("before indexing")) return kExitFatal;
  BcastString(&known_text, comm);
  std::map<std::string, std::string> known;
  {
    std::istringstream in(known_text);
    std::string line;
    while (std::getline(in, line)) {
      const auto tab = line.rfind('\t');
      if (tab != std::string::npos) known[line.substr(0, tab)] = line.substr(tab + 1);
    }
  }

  // Dynamic phase: one sample per rank at a time.
  WorkQueueOptions queue;
  queue.prefetch = options.prefetch;
  queue.coordinator_works = options.coordinator_works == "yes" ||
                            (options.coordinator_works == "auto" && size <= 4) || size == 1;
  auto process = [&](int64_t index) {
    WorkResult r = IndexSample(catalogue.entries[index], index, index_options, known);
    r.rank = rank;
    return r.Serialize();
  };
  std::unique_ptr<Writer> writer;
  if (rank == 0) {
    writer = std::make_unique<Writer>(store.get(), &catalogue, &options, job_id);
    spdlog::info("job {}: {} samples on {} ranks (rank 0 {})", job_id, catalogue.entries.size(),
                 size, queue.coordinator_works ? "coordinates and indexes" : "coordinates");
    try {
      RunCoordinator(static_cast<int64_t>(catalogue.entries.size()), comm, queue, process,
                     [&](std::string bytes) { writer->OnResult(bytes); },
                     [&] { writer->progress().MaybePrint(); });
    } catch (const store::StoreError& e) {
      fatal = e.what();
    }
  } else {
    RunWorker(comm, queue, process);
  }
  if (stopped("while indexing")) return kExitFatal;

  // Collective phase: samples above --mpi-fft-threshold, all ranks on one sample at a time.
  std::vector<int64_t> big;
  if (rank == 0)
    for (const auto& r : writer->deferred()) big.push_back(r.index);
  uint64_t num_big = big.size();
  MPI_Bcast(&num_big, 1, MPI_UINT64_T, 0, comm);
  big.resize(num_big);
  MPI_Bcast(big.data(), static_cast<int>(num_big), MPI_INT64_T, 0, comm);
  for (uint64_t k = 0; k < num_big; ++k) {
    const io::CatalogueEntry& entry = catalogue.entries[big[k]];
    WorkResult r = rank == 0 ? writer->deferred()[k] : WorkResult{};
    std::string stage = "reconstruct";
    bool failed = false;
    try {  // a store fault, also one from Fail's error record, stops the job
      try {
        photometric::ReconstructReport report;
        PhotometricSample sample;
        const auto start = SteadyClock::now();
        Surface surface = photometric::DistributedReconstruct(
            entry.path, entry.id, index_options.reconstruct, comm, &report, &sample);
        if (rank == 0) {
          r.times.solve_ms += report.solve_ms;
          r.times.integrate_ms += std::max(0.0, MsSince(start) - report.solve_ms);
          stage = "features";
          auto records = BuildRecords(entry, sample, surface, report, r.content_hash,
                                      index_options, &r.times);
          stage = "store";
          writer->Commit(entry, std::move(records), &r.times);
        }
      } catch (const photometric::ReconstructError& e) {
        // The sample changed on disk since the dynamic pass read it, or cannot be reconstructed.
        const bool unreadable = e.failure() == photometric::ReconstructFailure::kUnreadable;
        if (rank == 0) writer->Fail(entry, unreadable ? "read" : stage, e.cause()), failed = true;
      } catch (const SampleError& e) {
        if (rank == 0) writer->Fail(entry, stage, e.cause()), failed = true;
      } catch (const store::StoreWriteError&) {
        throw;
      } catch (const std::exception& e) {
        if (rank == 0) writer->Fail(entry, stage, e.what()), failed = true;
      }
    } catch (const store::StoreWriteError& e) {
      fatal = e.what();
    }
    if (stopped("in the collective pass")) return kExitFatal;
    if (rank == 0) {
      writer->Finish(r, failed);
      writer->progress().MaybePrint();
    }
  }

  // CPU seconds of every rank (user + system), to tell a slow job from a starved one.
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  double cpu_s = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
                 usage.ru_stime.tv_usec * 1e-6;
  double total_cpu_s = 0;
  MPI_Reduce(&cpu_s, &total_cpu_s, 1, MPI_DOUBLE, MPI_SUM, 0, comm);

  int exit_code = kExitOk;
  if (rank == 0) try {
    writer->progress().PrintNow();
    store->Flush();
    const double wall_s = MsSince(job_start) / 1000.0;
    json summary = writer->Summary(catalogue, size, pruned, wall_s);
    summary["cpu_s"] = total_cpu_s;
    summary["store_bytes"] = store->DiskBytes();
    summary["store_samples"] = store->SampleHashes().size();
    const bool any_failed = writer->failed() > 0 || !catalogue.issues.empty();
    exit_code = any_failed ? kExitSampleFailures : kExitOk;
    json job = json::parse(store->GetJob(job_id).value_or("{}"), nullptr, false);
    if (!job.is_object()) job = json::object();
    job["state"] = "complete";
    job["finished_unix_ms"] = UnixMs();
    for (const char* key : {"indexed", "skipped", "failed", "pruned", "wall_s"})
      job[key] = summary[key];
    store->PutJob(job_id, job.dump());
    store->Flush();
    const std::string text = summary.dump(2);
    std::cout << text << std::endl;
    if (!options.summary.empty()) {
      std::ofstream out(options.summary);
      out << text << "\n";
      if (!out) spdlog::error("cannot write summary {}", options.summary.string());
    }
  } catch (const store::StoreError& e) {
    spdlog::error("job {} stopped while finishing: {}; samples committed before are kept, and a "
                  "rerun after the fault is removed resumes from them",
                  job_id, e.what());
    exit_code = kExitFatal;
  }
  MPI_Bcast(&exit_code, 1, MPI_INT, 0, comm);
  return exit_code;
}

}  // namespace textile::index
