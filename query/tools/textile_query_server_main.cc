// textile-query-server: the gRPC query service over a feature store (docs/query.md).
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <fftw3.h>

#include "indexer/tools/image_limit_flags.h"
#include "indexer/tools/reconstruct_flags.h"
#include "indexer/serving/grpc_server.h"
#include "indexer/serving/telemetry.h"
#include "query/service/local_engine.h"
#include "query/service/mpi_engine.h"
#include "query/service/query_service.h"

namespace {

// Started by mpirun (Open MPI, or a PMI launcher such as srun)?
bool UnderMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

std::vector<textile::query::TableKey> ParseTables(const std::string& list) {
  std::vector<textile::query::TableKey> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(textile::query::ParseTableKey(item));
  return out;
}

// The catalogue's figures beside the request metrics (docs/operations.md, "Metrics").
void AddCatalogueMetrics(textile::serving::Telemetry& telemetry, const textile::query::SearchEngine& engine) {
  using textile::query::SearchEngine;
  telemetry.AddGauge("textile_catalogue_samples", "Samples in the served snapshot",
                     [&engine] { return double(engine.Info()->samples); });
  telemetry.AddGauge("textile_snapshot_version", "Store sequence number of the served snapshot",
                     [&engine] { return double(engine.Info()->sequence); });
  telemetry.AddGauge("textile_catch_up_lag_seconds", "Seconds since the last catch-up with the store",
                     [&engine] {
                       const int64_t last = engine.Info()->last_catch_up_unix_ms;
                       const int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                                               std::chrono::system_clock::now().time_since_epoch())
                                               .count();
                       return last > 0 ? double(now - last) / 1000 : 0.0;
                     });
  telemetry.AddGauge("textile_resident_bytes", "Resident memory, summed over the ranks", [&engine] {
    const auto info = engine.Info();
    return double(info->ranks > 1 ? info->resident_bytes : textile::serving::ProcessResidentBytes());
  });
}

}  // namespace

int main(int argc, char** argv) {
  using namespace textile;
  // Before any thread exists, so the signal waiter alone receives SIGTERM.
  serving::BlockTerminationSignals();

  CLI::App app{
      "textile-query-server: exact offset-invariant similarity search over a feature store, "
      "served as textile.v1.QueryService (with grpc.health.v1 and server reflection). Prints "
      "'listening on HOST:PORT' once it serves; SIGTERM drains the calls in flight and exits 0. "
      "Under mpirun every rank holds the samples whose id hashes to it and rank 0 serves."};
  std::string db, tables, secondary_dir;
  serving::ServeOptions serve;
  serve.name = "textile-query-server";
  serve.listen = "127.0.0.1:50051";
  serve.max_request_bytes = 64 << 20;  // uploaded captures
  query::ServiceOptions service;
  service.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  double catch_up_s = 2;
  query::ClusterIndexOptions index;
  app.add_option("--db", db, "feature store directory (written by textile-index)")
      ->required()
      ->check(CLI::ExistingDirectory);
  // --listen, --max-request-bytes, --max-call-seconds, --drain-seconds, who may call (docs/operations.md).
  serving::AddServeFlags(app, &serve);
  app.add_option("--tables", tables,
                 "comma-separated METHOD/DATA[~TRANSFORM] tables to load (default: every table in "
                 "the store and the transformed tables of the default fused rankings)");
  app.add_option("--threads", service.threads, "searches running at a time")->capture_default_str();
  app.add_option("--max-queue", service.max_queue,
                 "searches waiting beyond which Search answers RESOURCE_EXHAUSTED")
      ->capture_default_str();
  app.add_option("--catch-up-interval", catch_up_s,
                 "seconds between catching up with a running textile-index (0: never)")
      ->capture_default_str();
  app.add_option("--secondary-dir", secondary_dir,
                 "directory for the RocksDB secondary instance's own files (default: a temp dir)");
  app.add_option("--max-k", service.limits.max_k, "largest k a search may ask for")
      ->capture_default_str();
  app.add_option("--max-upload-pixels", service.limits.max_upload_pixels,
                 "pixels an uploaded image or capture (all its images and mask) may decode to")
      ->capture_default_str();
  app.add_option("--query-scales", service.limits.default_scales,
                 "zooms an uploaded query is searched at, 2^(j/4) apart, when its request "
                 "leaves scales 0: 1 (off), 3 or 5")
      ->capture_default_str()
      ->check(CLI::IsMember({1, 3, 5}));
  app.add_option("--clusters", index.clusters, "clusters per index (0: about sqrt(rows))")
      ->capture_default_str();
  app.add_option("--projection-dims", index.projection_dims,
                 "dimensions of the contractive projection checked first")
      ->capture_default_str();
  app.add_option("--block-rows", index.block_rows,
                 "rows per bounding box inside a cluster (a block skipped with one check)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  // Uploaded captures are reconstructed with textile-index's flags and defaults.
  tools::AddReconstructFlags(app, &service.reconstruct);
  tools::AddImageLimitFlags(app);
  app.add_option("--scratch-dir", service.scratch_dir,
                 "where uploads are written while they are featurised")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  service.max_call_s = serve.max_call_s;
  const query::MpiOptions mpi_options{catch_up_s, 64, service.threads};
  try {
    serve.Check();  // before loading the catalogue, which can take long
    service.Check();
    index.Check();
    mpi_options.Check();
  } catch (const std::invalid_argument& e) {
    std::cerr << "textile-query-server: " << e.what() << "\n";
    return 2;
  }

  // Deterministic FFT plans, as textile-index uses: an uploaded image gives the vectors that
  // indexing the same file stores.
  fftw_set_timelimit(0);
  int rank = 0, ranks = 1;
  const bool mpi = UnderMpi();
  if (mpi) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    if (provided < MPI_THREAD_SERIALIZED) {
      std::cerr << "textile-query-server: MPI lacks MPI_THREAD_SERIALIZED\n";
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  }
  int rc = 0;
  try {
    query::ServingOptions serving;
    serving.db = db;
    serving.secondary_dir =
        secondary_dir.empty() ? std::filesystem::path()
                              : std::filesystem::path(secondary_dir) / ("rank" + std::to_string(rank));
    serving.catalogue.tables = ParseTables(tables);
    serving.catalogue.segment.index = index;
    serving.catalogue.threads = service.threads;
    auto log = [rank](const std::string& line) {
      std::cerr << "textile-query-server[" << rank << "]: " << line << "\n";
    };
    serving.catalogue.log = log;

    if (ranks > 1 && rank > 0) {
      query::RunShardWorker(serving, MPI_COMM_WORLD, mpi_options, log);
    } else {
      std::unique_ptr<query::SearchEngine> engine;
      if (ranks > 1)
        engine = std::make_unique<query::MpiEngine>(serving, MPI_COMM_WORLD, mpi_options, log);
      else
        engine = std::make_unique<query::LocalEngine>(serving, catch_up_s, log);
      const auto info = engine->Info();
      log("loaded " + std::to_string(info->samples) + " samples, " +
          std::to_string(info->tables.size()) + " tables on " + std::to_string(ranks) +
          " rank(s) in " + std::to_string(info->load_s) + " s (" +
          std::to_string(info->samples ? info->memory_bytes / info->samples : 0) +
          " bytes per sample)");
      {
        query::QueryService query_service(*engine, service);
        serving::Telemetry telemetry(serve.telemetry);
        AddCatalogueMetrics(telemetry, *engine);
        serve.metrics = &telemetry;
        serve.health_services = {"textile.v1.QueryService"};
        rc = serving::ServeUntilSignal({&query_service}, serve);
      }  // the service's queued searches finish here, then the engine stops (and the ranks)
      engine->Stop();
    }
  } catch (const std::exception& e) {
    std::cerr << "textile-query-server: " << e.what() << "\n";
    if (mpi && ranks > 1) MPI_Abort(MPI_COMM_WORLD, 2);
    rc = 2;
  }
  if (mpi) MPI_Finalize();
  return rc;
}
