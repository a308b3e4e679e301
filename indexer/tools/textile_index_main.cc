// textile-index: reconstructs and featurises a catalogue into the feature store across MPI ranks.
//   mpirun -np N textile-index --catalogue manifest.jsonl --db DIR
#include <csignal>
#include <cstdlib>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fftw3-mpi.h>
#include <mpi.h>
#include <opencv2/core.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "indexer/core/fftw_planner.h"
#include "indexer/index/index_job.h"
#include "indexer/tools/image_limit_flags.h"
#include "indexer/tools/reconstruct_flags.h"

int main(int argc, char** argv) {
  using namespace textile;
  index::JobOptions options;
  std::string map_encoding = "raw", log_level = "info";
  int threads = 1;
  CLI::App app{
      "textile-index: photometric reconstruction and texture features of a whole catalogue into "
      "a RocksDB feature store, across MPI ranks.\n"
      "  mpirun -np N textile-index --catalogue manifest.jsonl --db DIR\n"
      "Resumable (samples whose content hash is stored are skipped), crash-safe (one atomic "
      "commit per sample). Exit status: 0 all indexed, 1 some samples or manifest lines failed "
      "(see the summary and the store's errors column family), 2 fatal."};
  app.add_option("--catalogue,--manifest", options.manifest,
                 "JSON Lines manifest: {\"id\", \"path\", \"class\"} per line")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--db", options.db, "feature store directory (created if missing)")->required();
  app.add_option("--root", options.root,
                 "catalogue root that sample paths must stay inside (default: the manifest's dir)");
  app.add_flag("--allow-outside-root", options.allow_outside_root,
               "accept sample paths that resolve outside the catalogue root");
  app.add_flag("--force", options.index.force, "re-index samples even if their hash is stored");
  app.add_flag("--prune", options.prune,
               "delete samples (all their records) that the manifest no longer names");
  app.add_option("--mpi-fft-threshold", options.index.mpi_fft_threshold,
                 "samples with more pixels are solved and integrated by all ranks together "
                 "(FFTW-MPI slabs); 0 = never")
      ->default_val(2048 * 2048);
  tools::AddReconstructFlags(app, &options.index.reconstruct);
  tools::AddImageLimitFlags(app);
  app.add_option("--maps", map_encoding,
                 "GPU map encoding in the store: " + store::kMapEncodingNames.Joined(" | "))
      ->default_val("raw")
      ->check(CLI::IsMember(store::kMapEncodingNames.Names()));
  bool no_float_maps = false;
  app.add_flag("--no-float-maps", no_float_maps,
               "store only the GPU maps, not the float maps and mask textile-store export needs "
               "(~28 bytes per pixel less)");
  app.add_option("--summary", options.summary, "also write the JSON summary to this file");
  app.add_option("--coordinator-works", options.coordinator_works,
                 "rank 0 indexes too: auto (when <= 4 ranks) | yes | no")
      ->default_val("auto")
      ->check(CLI::IsMember({"auto", "yes", "no"}));
  app.add_option("--prefetch", options.prefetch, "work chunks queued per worker rank")
      ->default_val(2)
      ->check(CLI::Range(1, 64));
  app.add_option("--write-path", options.write_path,
                 "how records reach the store: batch (each sample's records sent to rank 0, one "
                 "WriteBatch each) | sst (every rank writes SST files, rank 0 ingests them) | "
                 "auto (sst from 2 samples on)")
      ->default_val("auto")
      ->check(CLI::IsMember({"auto", "batch", "sst"}));
  app.add_option("--compactions", options.compactions,
                 "sst with worker ranks: where the store's compactions run: workers (rank 0 only "
                 "coordinates and ingests) | writer (RocksDB on rank 0)")
      ->default_val("workers")
      ->check(CLI::IsMember({"workers", "writer"}));
  app.add_option("--chunk", options.chunk,
                 "sst: most samples per work message and SST batch (guided: smaller near the end)")
      ->default_val(64)
      ->check(CLI::Range(1, 1 << 20));
  app.add_flag("--skip-compute", options.index.skip_compute,
               "benchmark the write path: each rank reconstructs only its first sample and stores "
               "copies of its records under the other samples' ids (files still read and hashed)");
  app.add_option("--threads", threads, "OpenCV threads per rank (1: one core per rank)")
      ->default_val(1);
  app.add_option("--progress-interval", options.progress_interval_s,
                 "seconds between progress lines on stderr")
      ->default_val(1.0);
  bool fftw_measure = false;
  app.add_flag("--fftw-measure", fftw_measure,
               "let FFTW time its candidate plans (FFTW_MEASURE): faster transforms, but the plan "
               "and so the last bit of some features can differ between processes and reruns");
  app.add_flag("--sync", options.sync, "fsync the write-ahead log on every commit");
  app.add_option("--log-level", log_level, "trace | debug | info | warn | error")
      ->default_val("info");

  // Parse before MPI_Init so --help works without mpirun; every rank parses the same argv.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : index::kExitFatal;
  }
  try {
    options.Check();
  } catch (const std::invalid_argument& e) {
    std::cerr << "textile-index: " << e.what() << "\n";
    return index::kExitFatal;
  }

  // A file size limit (ulimit -f) then fails the write with EFBIG, which the store reports and
  // the job stops on, instead of SIGXFSZ killing the rank mid-write.
  std::signal(SIGXFSZ, SIG_IGN);
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MakeFftwPlannerThreadSafe();  // before any thread or plan: one planner lock for the process
  fftw_mpi_init();
  // Byte-identical features across ranks and reruns: textile::features plans with FFTW_MEASURE,
  // whose choice depends on timings. A zero time limit makes the planner stop after its
  // deterministic FFTW_ESTIMATE pass (FFTW manual, fftw_set_timelimit).
  if (!fftw_measure) fftw_set_timelimit(0.0);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  auto logger = spdlog::stderr_color_mt("textile-index");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [rank " + std::to_string(rank) + "] [%l] %v");
  spdlog::set_level(rank == 0 ? spdlog::level::from_str(log_level) : spdlog::level::warn);
  cv::setNumThreads(threads);
  options.index.reconstruct.ps.num_threads = threads;

  int code = index::kExitFatal;
  try {
    options.index.map_encoding = store::ParseMapEncoding(map_encoding);
    options.index.float_maps = !no_float_maps;
    code = index::RunIndexJob(options, MPI_COMM_WORLD);
  } catch (const std::exception& e) {
    spdlog::error("fatal: {}", e.what());
    MPI_Abort(MPI_COMM_WORLD, index::kExitFatal);
  }
  fftw_mpi_cleanup();
  MPI_Finalize();
  return code;
}
