// textile-query: the query service's command-line client (docs/query.md).
#include <cstdio>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/io/catalogue.h"
#include "proto/textile/v1/query.grpc.pb.h"
#include "query/service/query_client.h"
#include "query/tables/table_layout.h"

namespace {

using namespace textile;

struct Query {
  std::string id;
  v1::SearchRequest request;
};

void PrintText(const Query& q, const v1::SearchResponse& r, bool per_method) {
  std::printf("query %s (%s%s%s, snapshot %llu, %.1f ms, %lld exact distances)\n", q.id.c_str(),
              r.method().c_str(), r.data().empty() ? "" : "/", r.data().c_str(),
              (unsigned long long)r.snapshot(), r.stats().search_ms(),
              (long long)r.stats().refined());
  int rank = 0;
  for (const v1::Match& m : r.matches()) {
    std::printf("%4d  %-24s %-16s distance %-12.6g rotation %7.2f deg", ++rank, m.id().c_str(),
                m.class_name().c_str(), m.distance(), m.rotation_deg());
    if (per_method)
      for (const auto& d : m.method_distances())
        std::printf("  %s/%s%s%s %.4g", d.method().c_str(), d.data().c_str(),
                    d.transform().empty() ? "" : "~", d.transform().c_str(), d.distance());
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "textile-query: asks a textile-query-server for the stored samples most similar to a "
      "query (a stored id, an image, a photometric sample directory, or every entry of a "
      "manifest). Without --method it uses the default fused ranking. --json prints one line "
      "per query: {\"query\": ID, \"matches\": [{\"id\", \"class\", \"distance\", "
      "\"rotation_deg\", \"scale\"}, ...]}."};
  std::string server, id, image, sample, list, method, data, mode = "exact", weights;
  int k = 10, scales = 0;
  double deadline_ms = 0;
  bool fused = false, exclude_self = false, json = false, per_method = false;
  app.add_option("--server", server, "HOST:PORT, or a comma-separated list (round_robin)")
      ->required();
  auto* by_id = app.add_option("--id", id, "a stored sample id");
  auto* by_image = app.add_option("--image", image, "a plain image file (PNG or TIFF)");
  auto* by_sample = app.add_option("--sample", sample, "a DiLiGenT photometric sample directory");
  auto* by_list = app.add_option("--list", list,
                                 "a manifest of query samples ({\"id\", \"path\"} lines, paths "
                                 "relative to the manifest)");
  by_id->excludes(by_image, by_sample, by_list);
  by_image->excludes(by_sample, by_list);
  by_sample->excludes(by_list);
  auto* method_option = app.add_option("--method", method, "feature method (with --data)");
  auto* data_option = app.add_option("--data", data, "data type: albedo | normal | gradient");
  auto* fused_flag = app.add_flag("--fused", fused, "the default fused ranking (the default)");
  auto* weights_option = app.add_option("--fuse", weights,
                                        "a fused ranking: TABLE[:WEIGHT],... with TABLE "
                                        "METHOD/DATA[~centred|~sqrt] (weight 1 when left out)");
  method_option->needs(data_option);
  data_option->needs(method_option);
  method_option->excludes(fused_flag, weights_option);
  app.add_option("--k", k, "matches per query (up to the catalogue's size)")->capture_default_str();
  app.add_flag("--exclude-self", exclude_self, "leave out the stored sample with the query's id");
  app.add_flag("--json", json, "one JSON object per query and line");
  app.add_flag("--per-method", per_method, "text output: a fused match's distance per table too");
  app.add_option("--mode", mode, "exact | approx | brute")
      ->capture_default_str()
      ->check(CLI::IsMember({"exact", "approx", "brute"}));
  app.add_option("--scales", scales,
                 "zooms an uploaded query is searched at, 2^(j/4) apart: 1 (off), 3 or 5 "
                 "(0: the server's --query-scales)")
      ->capture_default_str()
      ->check(CLI::IsMember({0, 1, 3, 5}));
  app.add_option("--deadline-ms", deadline_ms, "per-query deadline (0: none)");
  serving::ClientSecurityOptions security;
  serving::AddClientSecurityFlags(app, &security);
  CLI11_PARSE(app, argc, argv);
  if (id.empty() && image.empty() && sample.empty() && list.empty()) {
    std::cerr << "textile-query: one of --id, --image, --sample, --list is required\n";
    return 2;
  }

  v1::SearchRequest base;
  base.set_method(method);
  base.set_data(data);
  base.set_k(k);
  base.set_scales(scales);
  base.set_exclude_self(exclude_self);
  base.set_mode(mode == "approx" ? v1::APPROXIMATE : mode == "brute" ? v1::BRUTE_FORCE : v1::EXACT);
  try {
    // Checked here with the server's rules (query::ParseFusion), sent as text.
    if (!weights.empty()) base.set_fusion(query::ToString(query::ParseFusion(weights)));
  } catch (const std::exception& e) {
    std::cerr << "textile-query: --fuse: " << e.what() << "\n";
    return 2;
  }

  // The queries (read one at a time for --list, so a large manifest streams).
  std::vector<std::pair<std::string, std::filesystem::path>> paths;
  int failures = 0;
  if (!list.empty()) {
    const io::Catalogue catalogue = io::ReadCatalogue(list);
    for (const auto& issue : catalogue.issues) {
      std::cerr << "textile-query: " << list << " line " << issue.line << ": " << issue.cause << "\n";
      ++failures;
    }
    for (const auto& entry : catalogue.entries) paths.emplace_back(entry.id, entry.path);
  } else if (!image.empty()) {
    paths.emplace_back(std::filesystem::path(image).stem().string(), image);
  } else if (!sample.empty()) {
    paths.emplace_back(std::filesystem::path(sample).filename().string(), sample);
  }

  std::unique_ptr<v1::QueryService::Stub> stub;
  try {
    stub = v1::QueryService::NewStub(query::MakeChannel(server, security));
  } catch (const std::exception& e) {
    std::cerr << "textile-query: " << e.what() << "\n";
    return 2;
  }
  auto run = [&](Query& q) {
    grpc::ClientContext context;
    if (deadline_ms > 0)
      context.set_deadline(std::chrono::system_clock::now() +
                           std::chrono::microseconds(int64_t(deadline_ms * 1000)));
    v1::SearchResponse response;
    const grpc::Status status = stub->Search(&context, q.request, &response);
    if (!status.ok()) {
      std::cerr << "textile-query: query " << q.id << ": " << status.error_message() << " (code "
                << status.error_code() << ")\n";
      ++failures;
      return;
    }
    if (json)
      std::cout << query::ResponseToJson(q.id, response).dump() << "\n";
    else
      PrintText(q, response, per_method);
    std::cout.flush();
  };
  if (!id.empty()) {
    Query q{id, base};
    q.request.set_sample_id(id);
    run(q);
  }
  for (const auto& [query_id, path] : paths) {
    Query q{query_id, base};
    try {
      query::SetQueryFromPath(path, query_id, &q.request);
    } catch (const std::exception& e) {
      std::cerr << "textile-query: " << e.what() << "\n";
      ++failures;
      continue;
    }
    run(q);
  }
  return failures == 0 ? 0 : 1;
}
