// The query server's resident memory over many catch-ups with a writer that keeps the store
// open (docs/operations.md, "Memory over time"): flat while the catalogue stays the same, and
// grown by no more than its tables' own bytes (Stats) while the catalogue triples. The server is
// the real binary on loopback port 0 over a RocksDB store this test writes as the primary.
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "tests/testing/query_test_util.h"
#include "tests/testing/server_process.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

using textile::testing::FeatureSample;
using textile::testing::ServerProcess;
using textile::testing::TempDir;

// 12 textures at 3 rotations (36 samples, ids t000_r0 ... t011_r2).
const std::vector<FeatureSample>& Catalogue() {
  static const auto samples = textile::testing::ProceduralFeatureCatalogue(12, {0, 40, 110});
  return samples;
}

// VmRSS of a process, in bytes (/proc/PID/status).
int64_t VmRss(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stoll(line.substr(6)) * 1024;
  return -1;
}

v1::StatsResponse Stats(v1::QueryService::Stub& stub) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  v1::StatsResponse stats;
  EXPECT_TRUE(stub.Stats(&context, v1::StatsRequest(), &stats).ok());
  return stats;
}

int64_t TableBytes(const v1::StatsResponse& stats) {
  int64_t bytes = 0;
  for (const v1::Table& t : stats.tables()) bytes += t.bytes();
  return bytes;
}

void ExpectSearchFinds(v1::QueryService::Stub& stub, const std::string& id) {
  v1::SearchRequest request;
  request.set_sample_id(id);
  request.set_k(3);
  v1::SearchResponse response;
  const grpc::Status status = testing::Call(stub, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_GT(response.matches_size(), 0);
  EXPECT_EQ(response.matches(0).id(), id);
}

std::vector<std::string> ServerArgv(const std::filesystem::path& store) {
  // A catch-up every millisecond: a thousand of them in seconds.
  return {testing::Bin("textile-query-server"), "--db", store.string(), "--listen", "127.0.0.1:0",
          "--threads", "1", "--catch-up-interval", "0.001"};
}

// Catch-ups until Stats counts `until`, while the writer records a job's progress every tenth
// catch-up (a new store sequence with no sample changed, as a running textile-index leaves
// between samples; the others find nothing new) and a search runs now and then; the largest
// VmRSS seen.
int64_t CatchUpsWithJobWrites(v1::QueryService::Stub& stub, store::FeatureStore& writer,
                              pid_t server, int64_t until) {
  int64_t peak = 0, written_at = -10;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  for (int round = 0;; ++round) {
    const int64_t done = Stats(stub).catch_ups();
    peak = std::max(peak, VmRss(server));
    if (done >= until) return peak;
    if (done >= written_at + 10) {
      writer.PutJob("progress", "{\"catch_ups\":" + std::to_string(done) + "}");
      written_at = done;
    }
    if (round % 20 == 0) ExpectSearchFinds(stub, "t001_r1");
    if (std::chrono::steady_clock::now() > give_up) {
      ADD_FAILURE() << "the server did not reach " << until << " catch-ups";
      return peak;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

TEST(ServerMemory, FlatOverAThousandCatchUpsOnAnUnchangedCatalogue) {
  TempDir dir("query_memory_flat");
  testing::WriteStore(dir / "store", Catalogue());
  auto writer = store::FeatureStore::Open(dir / "store");
  ServerProcess server(ServerArgv(dir / "store"));
  auto stub = testing::Stub(server.address());
  // Warm-up: the first catch-ups (RocksDB's secondary reads the writer's MANIFEST and log,
  // gRPC's and the allocator's first buffers).
  CatchUpsWithJobWrites(*stub, *writer, server.pid(), 100);
  const int64_t warm = VmRss(server.pid());
  const v1::StatsResponse before = Stats(*stub);
  const int64_t peak = CatchUpsWithJobWrites(*stub, *writer, server.pid(), before.catch_ups() + 1000);
  const v1::StatsResponse after = Stats(*stub);
  EXPECT_GE(after.catch_ups() - before.catch_ups(), 1000);
  EXPECT_GT(after.snapshot(), before.snapshot());  // the job records were caught up with
  EXPECT_EQ(after.samples(), int64_t(Catalogue().size()));
  EXPECT_EQ(TableBytes(after), TableBytes(before));
  std::printf("VmRSS after %lld catch-ups %.2f MiB, highest over the next %lld %.2f MiB (%+.2f %%)\n",
              (long long)before.catch_ups(), warm / 1048576.0,
              (long long)(after.catch_ups() - before.catch_ups()), peak / 1048576.0,
              100.0 * (peak - warm) / warm);
  EXPECT_LE(peak, warm + warm / 50) << "more than +2 % over 1,000 catch-ups";
  EXPECT_EQ(server.Terminate(), 0) << server.Stderr();
}

TEST(ServerMemory, GrowsByItsTablesWhileTheCatalogueTriples) {
  TempDir dir("query_memory_growth");
  const auto& all = Catalogue();
  const size_t start = all.size() / 3;  // 4 textures
  testing::WriteStore(dir / "store", {all.begin(), all.begin() + start});
  auto writer = store::FeatureStore::Open(dir / "store");
  ServerProcess server(ServerArgv(dir / "store"));
  auto stub = testing::Stub(server.address());
  CatchUpsWithJobWrites(*stub, *writer, server.pid(), 100);
  const int64_t rss0 = VmRss(server.pid());
  const int64_t tables0 = TableBytes(Stats(*stub));
  int64_t peak_net = 0;
  // One texture (3 samples) per textile-index run, each flushed as textile-index leaves the store.
  for (size_t next = start; next < all.size(); next += 3) {
    textile::testing::CommitSamples(*writer, {all.begin() + next, all.begin() + next + 3});
    writer->Flush();
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(1);
    v1::StatsResponse stats;
    while ((stats = Stats(*stub)).samples() < int64_t(next + 3)) {
      ASSERT_LT(std::chrono::steady_clock::now(), give_up) << "the server did not catch up";
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ExpectSearchFinds(*stub, all[next + 2].id);
    peak_net = std::max(peak_net, VmRss(server.pid()) - TableBytes(stats) - (rss0 - tables0));
  }
  const v1::StatsResponse end = Stats(*stub);
  ASSERT_EQ(end.samples(), int64_t(all.size()));
  const int64_t rss1 = VmRss(server.pid());
  const int64_t tables1 = TableBytes(end);
  std::printf("samples %zu -> %zu: VmRSS %.2f -> %.2f MiB, tables %.2f -> %.2f MiB; net of the tables "
              "%+.2f %% at the end, %+.2f %% at most\n",
              start, all.size(), rss0 / 1048576.0, rss1 / 1048576.0, tables0 / 1048576.0,
              tables1 / 1048576.0, 100.0 * ((rss1 - tables1) - (rss0 - tables0)) / rss0,
              100.0 * peak_net / rss0);
  EXPECT_GT(tables1, 2 * tables0);
  EXPECT_LE(peak_net, rss0 / 10) << "grew more than +10 % beyond its tables' own bytes";
  EXPECT_EQ(server.Terminate(), 0) << server.Stderr();
}

}  // namespace
}  // namespace textile::query
