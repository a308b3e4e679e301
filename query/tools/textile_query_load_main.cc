// textile-query-load: a bounded load test of a running textile-query-server (docs/query.md): N searches at concurrency C, every status counted, the server's resident memory
// after a warm-up and at the end.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "indexer/io/catalogue.h"
#include "proto/textile/v1/query.grpc.pb.h"
#include "query/service/query_client.h"

namespace {

using namespace textile;
using Clock = std::chrono::steady_clock;

// The server's Stats; none when it does not answer.
std::optional<v1::StatsResponse> ServerStats(v1::QueryService::Stub& stub) {
  grpc::ClientContext context;
  v1::StatsResponse stats;
  if (!stub.Stats(&context, v1::StatsRequest(), &stats).ok()) return std::nullopt;
  return stats;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "textile-query-load: N searches at concurrency C against a running textile-query-server "
      "(stored ids from a manifest, cycling the default fused ranking and --method/--data); "
      "exits 1 if any search failed or the server's resident memory grew more than "
      "--max-growth after the warm-up."};
  std::string server, manifest, ids_text, method, data;
  int searches = 20000, concurrency = 64, k = 10;
  double max_growth = 0.10, deadline_s = 30;
  bool json = false;
  app.add_option("--server", server, "HOST:PORT (or a comma-separated list)")->required();
  app.add_option("--manifest", manifest, "catalogue manifest: the stored ids to query");
  app.add_option("--ids", ids_text, "comma-separated stored ids to query (instead of --manifest)");
  app.add_option("--searches", searches, "searches in all")->capture_default_str();
  app.add_option("--concurrency", concurrency, "searches in flight")->capture_default_str();
  app.add_option("--method", method, "also search this method (with --data), every other call");
  app.add_option("--data", data, "data type of --method");
  app.add_option("--k", k, "matches per search")->capture_default_str();
  app.add_option("--max-growth", max_growth, "allowed resident memory growth after warm-up")
      ->capture_default_str();
  app.add_option("--deadline", deadline_s, "seconds per search")->capture_default_str();
  app.add_flag("--json", json, "print the figures as one JSON object");
  serving::ClientSecurityOptions security;
  serving::AddClientSecurityFlags(app, &security);
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> ids;
  if (!manifest.empty())
    for (const auto& e : io::ReadCatalogue(manifest).entries) ids.push_back(e.id);
  for (size_t start = 0; start < ids_text.size();) {
    const size_t comma = std::min(ids_text.find(',', start), ids_text.size());
    if (comma > start) ids.push_back(ids_text.substr(start, comma - start));
    start = comma + 1;
  }
  if (ids.empty()) {
    std::cerr << "textile-query-load: no ids (--manifest or --ids)\n";
    return 2;
  }
  std::shared_ptr<grpc::Channel> channel;
  try {
    channel = query::MakeChannel(server, security);
  } catch (const std::exception& e) {
    std::cerr << "textile-query-load: " << e.what() << "\n";
    return 2;
  }
  auto stats_stub = v1::QueryService::NewStub(channel);
  const auto start_stats = ServerStats(*stats_stub);
  if (!start_stats) {
    std::cerr << "textile-query-load: " << server << " does not answer Stats\n";
    return 2;
  }

  const int warmup = std::max(1, searches / 10);
  std::atomic<int> next{0}, done{0};
  const int64_t rss_start = start_stats->resident_bytes();
  std::atomic<int64_t> rss_warm{0};  // 0 until the reading after the warm-up
  std::mutex mutex;
  std::map<int, int> errors;  // status code -> count
  std::vector<double> latency_ms(size_t(searches), 0.0);
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < concurrency; ++t)
    threads.emplace_back([&] {
      auto stub = v1::QueryService::NewStub(channel);
      for (int i; (i = next.fetch_add(1)) < searches;) {
        v1::SearchRequest request;
        request.set_sample_id(ids[size_t(i) % ids.size()]);
        request.set_k(k);
        if (!method.empty() && i % 2) {
          request.set_method(method);
          request.set_data(data);
        }
        grpc::ClientContext context;
        context.set_deadline(std::chrono::system_clock::now() +
                             std::chrono::milliseconds(int64_t(deadline_s * 1000)));
        v1::SearchResponse response;
        const auto t0 = Clock::now();
        const grpc::Status status = stub->Search(&context, request, &response);
        latency_ms[size_t(i)] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        if (!status.ok() || response.matches_size() == 0) {
          std::lock_guard<std::mutex> lock(mutex);
          ++errors[status.ok() ? -1 : int(status.error_code())];
        }
        if (done.fetch_add(1) + 1 == warmup)
          if (const auto stats = ServerStats(*stub)) rss_warm = stats->resident_bytes();
        const int d = done.load();
        if (d % 2000 == 0) {
          const double s = std::chrono::duration<double>(Clock::now() - start).count();
          std::fprintf(stderr, "textile-query-load: %d/%d searches, %.0f/s, ETA %.0f s\n", d,
                       searches, d / s, (searches - d) * s / d);
        }
      }
    });
  for (auto& t : threads) t.join();
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const auto end_stats = ServerStats(*stats_stub);
  if (!end_stats || rss_warm <= 0) {  // a growth figure without both readings would pass by default
    std::cerr << "textile-query-load: " << server << " did not answer Stats after the load\n";
    return 2;
  }
  const int64_t rss_end = end_stats->resident_bytes();
  int64_t table_bytes = 0;  // what the catalogue itself holds: its tables and indexes
  for (const v1::Table& t : end_stats->tables()) table_bytes += t.bytes();
  int failed = 0;
  for (const auto& [code, n] : errors) failed += n;
  std::sort(latency_ms.begin(), latency_ms.end());
  auto pct = [&](double p) { return latency_ms[size_t(p * (latency_ms.size() - 1))]; };
  const double growth = double(rss_end - rss_warm) / double(rss_warm);
  nlohmann::json out{{"searches", searches}, {"concurrency", concurrency},
                     {"errors", failed},     {"qps", searches / wall_s},
                     {"p50_ms", pct(0.5)},   {"p99_ms", pct(0.99)},
                     {"rss_start", rss_start}, {"rss_warm", rss_warm.load()},
                     {"rss_end", rss_end},   {"growth", growth},
                     {"samples", end_stats->samples()}, {"table_bytes", table_bytes}};
  nlohmann::json codes = nlohmann::json::object();
  for (const auto& [code, n] : errors) codes[code < 0 ? "empty" : std::to_string(code)] = n;
  out["error_codes"] = codes;
  if (json)
    std::cout << out.dump() << std::endl;
  else
    std::printf("%d searches at concurrency %d: %d errors, %.0f searches/s, p50 %.2f ms, p99 %.2f "
                "ms; server resident %.1f MB -> %.1f MB after warm-up -> %.1f MB (%+.1f %%)\n",
                searches, concurrency, failed, searches / wall_s, pct(0.5), pct(0.99),
                rss_start / 1e6, rss_warm.load() / 1e6, rss_end / 1e6, 100 * growth);
  return failed == 0 && growth <= max_growth ? 0 : 1;
}
