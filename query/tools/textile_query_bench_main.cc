// textile-query-bench: the query service's speed at catalogue scale (docs/benchmarks.md).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <set>
#include <sstream>
#include <thread>
#include <time.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "indexer/store/feature_store.h"
#include "query/search/fusion.h"
#include "query/service/serving_catalogue.h"
#include "query/tools/bench_catalogue.h"

namespace {

using namespace textile;
using namespace textile::query;
using Clock = std::chrono::steady_clock;

std::vector<TableKey> ParseTables(const std::string& list) {
  std::vector<TableKey> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(ParseTableKey(item));
  return out;
}

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * (v.size() - 1) + 0.5))];
}

struct Config {
  std::string method, data;  // "fused", "default" for the fused ranking
  std::vector<SearchTerm> terms;
};

double ThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct RunResult {
  std::vector<std::vector<Hit>> hits;  // per query
  std::vector<double> ms;
  std::vector<double> cpu_ms;  // this thread's CPU time (the machine may be shared)
  std::vector<SearchCounters> counters;
  double wall_s = 0;
};

// `queries` searches spread over `concurrency` threads (each takes the next query).
RunResult RunQueries(const Snapshot& snapshot, const Config& config, SearchMode mode,
                     const std::vector<QueryVectors>& queries, size_t count, int concurrency,
                     int k) {
  RunResult r;
  r.hits.resize(count);
  r.ms.resize(count);
  r.counters.resize(count);
  r.cpu_ms.resize(count);
  std::atomic<size_t> next{0};
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < concurrency; ++t)
    threads.emplace_back([&] {
      for (size_t i; (i = next.fetch_add(1)) < count;) {
        SearchSpec spec;
        spec.terms = config.terms;
        spec.k = k;
        spec.mode = mode;
        const auto t0 = Clock::now();
        const double c0 = ThreadCpuMs();
        r.hits[i] = Search(snapshot, spec, queries[i % queries.size()], nullptr, &r.counters[i]);
        r.cpu_ms[i] = ThreadCpuMs() - c0;
        r.ms[i] = Seconds(t0) * 1000;
      }
    });
  for (auto& t : threads) t.join();
  r.wall_s = Seconds(start);
  return r;
}

double Recall(const std::vector<std::vector<Hit>>& got, const std::vector<std::vector<Hit>>& truth) {
  size_t found = 0, total = 0;
  for (size_t q = 0; q < got.size() && q < truth.size(); ++q) {
    std::set<std::string> ids;
    for (const Hit& h : truth[q]) ids.insert(h.id);
    for (const Hit& h : got[q]) found += ids.count(h.id);
    total += truth[q].size();
  }
  return total ? double(found) / total : 0;
}

// What a run measures, from the command line.
struct BenchOptions {
  std::string db, base_features, base_manifest, tables_list;
  uint64_t samples = 1000000, seed = 1, query_seed = 7;
  double noise = 1.0;
  bool setup = false, json = false;
  int queries = 200, brute_queries = 3, k = 10, threads = 2;
  std::vector<int> concurrency = {1, 8};
  ClusterIndexOptions index;
};

void AddFlags(CLI::App& app, BenchOptions* o) {
  app.add_option("--db", o->db, "benchmark store directory")->required();
  app.add_flag("--setup", o->setup, "write the store first (it must not exist)");
  app.add_option("--base", o->base_features, "textile-features JSON Lines of the base samples")
      ->required();
  app.add_option("--base-manifest", o->base_manifest, "the base samples' manifest (their classes)")
      ->required();
  app.add_option("--tables", o->tables_list, "METHOD/DATA,... written and measured")->required();
  app.add_option("--samples", o->samples, "samples the setup writes")->capture_default_str();
  app.add_option("--seed", o->seed, "catalogue seed")->capture_default_str();
  app.add_option("--query-seed", o->query_seed, "seed of the held-out queries")->capture_default_str();
  app.add_option("--noise", o->noise, "noise, in units of the base set's within-class distance")
      ->capture_default_str();
  app.add_option("--queries", o->queries, "exact and approximate queries per configuration")
      ->capture_default_str();
  app.add_option("--brute-queries", o->brute_queries,
                 "brute-force queries per thread and configuration")
      ->capture_default_str();
  app.add_option("--concurrency", o->concurrency, "concurrent searches, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--k", o->k, "matches per query")->capture_default_str();
  app.add_option("--threads", o->threads, "threads for setup and load")->capture_default_str();
  app.add_option("--clusters", o->index.clusters, "clusters per index (0: about sqrt(rows))")
      ->capture_default_str();
  app.add_option("--projection-dims", o->index.projection_dims, "projection dimensions")
      ->capture_default_str();
  app.add_option("--block-rows", o->index.block_rows, "rows per bounding box inside a cluster")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app.add_flag("--json", o->json, "print the results as one JSON object");
}

// The catalogue's parameters travel with the store (its jobs column family), so a run
// generates queries the way the setup generated the stored samples.
const std::string kJob = "textile-query-bench";

// A run on an existing store: its --noise and --seed unless given.
void ReadStoreParameters(const CLI::App& app, BenchOptions* o) {
  store::StoreOptions read;
  read.read_only = true;
  const auto job = store::FeatureStore::Open(o->db, read)->GetJob(kJob);
  if (!job) return;
  const auto j = nlohmann::json::parse(*job);
  if (!app.count("--noise")) o->noise = j.at("noise").get<double>();
  if (!app.count("--seed")) o->seed = j.at("seed").get<uint64_t>();
  std::cerr << "store written with noise " << o->noise << ", seed " << o->seed << "\n";
}

void PrintBase(const bench::BaseCatalogue& base) {
  std::cerr << "base: " << base.ids.size() << " samples\n";
  for (const auto& [key, s] : base.sigma)
    std::fprintf(stderr, "  %-22s within-class %.4g, between-class %.4g (ratio %.2f); noise sigma %.4g\n",
                 key.ToString().c_str(), base.within.at(key), base.between.at(key),
                 base.between.at(key) / base.within.at(key), s);
}

// --setup: writes the store and its parameters; the seconds it took.
double SetupStore(const BenchOptions& o, const bench::BaseCatalogue& base) {
  const auto start = Clock::now();
  bench::WriteStore(base, o.db, o.samples, o.seed, o.threads, [&](uint64_t done, uint64_t n) {
    const double s = Seconds(start);
    std::fprintf(stderr, "setup: %llu/%llu samples, %.0f samples/s, ETA %.0f s\n",
                 (unsigned long long)done, (unsigned long long)n, done / s, (n - done) * s / done);
  });
  const double setup_s = Seconds(start);
  std::fprintf(stderr, "setup: %.1f s\n", setup_s);
  store::FeatureStore::Open(o.db)->PutJob(
      kJob, nlohmann::json{{"noise", o.noise}, {"seed", o.seed}, {"samples", o.samples},
                           {"tables", o.tables_list}, {"base", o.base_features}, {"setup_s", setup_s}}
                .dump());
  return setup_s;
}

ServingOptions ServingFor(const BenchOptions& o, const std::vector<TableKey>& tables) {
  ServingOptions serving;
  serving.db = o.db;
  // The store's tables and the transformed ones the default fused ranking uses.
  serving.catalogue.tables = DefaultTables(tables);
  serving.catalogue.segment.index = o.index;
  serving.catalogue.threads = o.threads;
  serving.catalogue.log = [](const std::string& l) { std::cerr << l << "\n"; };
  return serving;
}

// Held-out queries: new samples of the same generator.
std::vector<QueryVectors> HeldOutQueries(const BenchOptions& o, const bench::BaseCatalogue& base,
                                         const Snapshot& snapshot) {
  std::vector<QueryVectors> query_vectors;
  for (int q = 0; q < std::max(o.queries, 1); ++q) {
    const bench::GeneratedSample g = bench::Generate(base, o.query_seed, uint64_t(q));
    QueryVectors v(g.values.begin(), g.values.end());
    // Transformed tables: the query's vector through the table's transform, as the service does.
    for (const auto& [key, layout] : snapshot.Layouts()) {
      if (key.transform == Transform::kNone || !v.count(key.Base())) continue;
      std::vector<float> values = v.at(key.Base());
      layout->ApplyTransform(values);
      v[key] = std::move(values);
    }
    query_vectors.push_back(std::move(v));
  }
  return query_vectors;
}

// One configuration per stored table, and the default fused ranking of the data types stored
// when every table of it is loaded.
std::vector<Config> Configs(const std::vector<TableKey>& tables, const Snapshot& snapshot) {
  std::vector<Config> configs;
  for (const TableKey& key : tables) configs.push_back({key.method, key.data, {{key, 1, 1}}});
  Config fused{"fused", "default", {}};
  for (const auto& [key, weight] : DefaultFusionTerms(tables, DataTypesOf(tables)))
    if (snapshot.scales.count(key)) fused.terms.push_back({key, weight, snapshot.scales.at(key)});
  if (fused.terms.size() == DefaultFusion(DataTypesOf(tables)).size()) configs.push_back(fused);
  return configs;
}

// One result row: latency, throughput, recall and the searches' mean counters (printed too).
nlohmann::json ResultRow(const Config& c, const char* mode, int conc, int k, const RunResult& r,
                         double recall) {
  nlohmann::json j{{"method", c.method}, {"data", c.data}, {"mode", mode},
                   {"concurrency", conc}, {"k", k},
                   {"p50_ms", Percentile(r.ms, 0.5)}, {"p99_ms", Percentile(r.ms, 0.99)},
                   {"qps", r.ms.size() / r.wall_s}, {"recall", recall}};
  double refined = 0, candidates = 0, visited = 0, total = 0, scanned = 0, boxes = 0;
  for (const SearchCounters& n : r.counters) {
    scanned += double(n.scanned) / r.counters.size();
    boxes += double(n.boxes) / r.counters.size();
    refined += double(n.refined) / r.counters.size();
    candidates += double(n.candidates) / r.counters.size();
    visited += double(n.clusters_visited) / r.counters.size();
    total += double(n.clusters_total) / r.counters.size();
  }
  j["refined"] = refined;
  j["candidates"] = candidates;
  j["scanned"] = scanned;
  j["boxes"] = boxes;
  j["cpu_p50_ms"] = Percentile(r.cpu_ms, 0.5);
  j["cpu_p99_ms"] = Percentile(r.cpu_ms, 0.99);
  std::fprintf(stderr,
               "%-20s %-6s c=%d  p50 %9.2f ms  p99 %9.2f ms (cpu %7.2f / %7.2f)  %8.1f q/s  "
               "recall %.4f  refined %.0f candidates %.0f scanned %.0f boxes %.0f clusters %.0f/%.0f\n",
               (c.method + "/" + c.data).c_str(), mode, conc, j["p50_ms"].get<double>(),
               j["p99_ms"].get<double>(), j["cpu_p50_ms"].get<double>(),
               j["cpu_p99_ms"].get<double>(), j["qps"].get<double>(), recall, refined,
               candidates, scanned, boxes, visited, total);
  return j;
}

// Exact against brute force on the queries both ran: every id and distance must agree.
void CheckExact(const Config& c, const RunResult& brute, const RunResult& exact) {
  bool identical = true;
  for (size_t q = 0; q < brute.hits.size(); ++q) {
    identical &= brute.hits[q].size() == exact.hits[q].size();
    for (size_t i = 0; identical && i < brute.hits[q].size(); ++i)
      identical &= brute.hits[q][i].id == exact.hits[q][i].id &&
                   brute.hits[q][i].distance == exact.hits[q][i].distance;
  }
  if (!identical) std::cerr << "EXACT DIFFERS FROM BRUTE FORCE for " << c.method << "\n";
}

// Relative contrast: a random row's distance over the k-th neighbour's. Near 1 no exact index
// can prune (every row is about as close as the neighbours).
void PrintContrast(const Snapshot& snapshot, const Config& c, const QueryVectors& query,
                   const std::vector<Hit>& neighbours, int k) {
  const Segment& seg = *snapshot.segments[0];
  std::vector<double> d;
  const uint32_t stride = std::max<uint32_t>(1, seg.size() / 1000);
  for (uint32_t slot = 0; slot < seg.size(); slot += stride) {
    double sum = 0;
    for (const SearchTerm& t : c.terms) {
      const FeatureTable& table = *seg.table(t.key);
      sum += t.weight / t.scale *
             table.layout().Distance(query.at(t.key), table.row_values(seg.row(t.key, slot))).distance;
    }
    d.push_back(sum);
  }
  std::fprintf(stderr, "%-20s contrast: median distance %.4g / %d-th neighbour %.4g = %.3f\n",
               (c.method + "/" + c.data).c_str(), Percentile(d, 0.5), k, neighbours.back().distance,
               Percentile(d, 0.5) / neighbours.back().distance);
}

// Brute force, exact and approximate search of every configuration at every concurrency.
nlohmann::json Measure(const BenchOptions& o, const Snapshot& snapshot,
                       const std::vector<Config>& configs,
                       const std::vector<QueryVectors>& query_vectors) {
  nlohmann::json results = nlohmann::json::array();
  for (const Config& c : configs) {
    for (int conc : o.concurrency) {
      const size_t brute_count = size_t(o.brute_queries) * conc;
      const RunResult brute =
          RunQueries(snapshot, c, SearchMode::kBruteForce, query_vectors, brute_count, conc, o.k);
      const RunResult exact =
          RunQueries(snapshot, c, SearchMode::kExact, query_vectors, size_t(o.queries), conc, o.k);
      const RunResult approx = RunQueries(snapshot, c, SearchMode::kApproximate, query_vectors,
                                          size_t(o.queries), conc, o.k);
      CheckExact(c, brute, exact);
      if (conc == o.concurrency.front() && !brute.hits.empty() && !brute.hits[0].empty())
        PrintContrast(snapshot, c, query_vectors[0], brute.hits[0], o.k);
      results.push_back(ResultRow(c, "brute", conc, o.k, brute, 1.0));
      results.push_back(ResultRow(
          c, "exact", conc, o.k, exact,
          Recall({exact.hits.begin(), exact.hits.begin() + brute.hits.size()}, brute.hits)));
      results.push_back(ResultRow(c, "approx", conc, o.k, approx, Recall(approx.hits, exact.hits)));
    }
  }
  return results;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "textile-query-bench: builds a benchmark feature store from real features (--setup) and "
      "measures exact, brute-force and approximate search on it in one run: p50/p99 latency, "
      "throughput and recall at each concurrency, load time and memory per sample."};
  BenchOptions o;
  AddFlags(app, &o);
  CLI11_PARSE(app, argc, argv);

  try {
    if (!o.setup) ReadStoreParameters(app, &o);
    const std::vector<TableKey> tables = ParseTables(o.tables_list);
    const bench::BaseCatalogue base = bench::LoadBase(o.base_features, o.base_manifest, tables, o.noise);
    PrintBase(base);
    const double setup_s = o.setup ? SetupStore(o, base) : 0;

    ServingCatalogue catalogue(ServingFor(o, tables));
    const int64_t rss_before = ResidentBytes();
    auto snapshot = catalogue.Prepare();
    snapshot->scales = ComputeScales(*snapshot);
    const double load_s = catalogue.load_s();
    const size_t stored = snapshot->Samples();
    const size_t memory = snapshot->MemoryBytes();
    const int64_t rss_after = ResidentBytes();
    std::fprintf(stderr, "loaded %zu samples in %.1f s; %zu bytes per sample (resident +%lld MB)\n",
                 stored, load_s, stored ? memory / stored : 0,
                 (long long)((rss_after - rss_before) >> 20));

    const std::vector<QueryVectors> query_vectors = HeldOutQueries(o, base, *snapshot);
    const nlohmann::json results = Measure(o, *snapshot, Configs(tables, *snapshot), query_vectors);
    nlohmann::json table_bytes = nlohmann::json::array();
    for (const auto& [key, bytes] : snapshot->TableBytes())
      table_bytes.push_back({{"table", key.ToString()}, {"method", key.method}, {"data", key.data},
                             {"bytes_per_sample", stored ? double(bytes) / stored : 0}});
    const nlohmann::json out{{"vectors", stored},
                             {"tables", table_bytes},
                             {"load_s", load_s},
                             {"bytes_per_sample", stored ? memory / stored : 0},
                             {"setup_s", setup_s},
                             {"results", results}};
    if (o.json) std::cout << out.dump() << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "textile-query-bench: " << e.what() << "\n";
    return 2;
  }
}
