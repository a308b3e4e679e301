#include "query/service/query_service.h"

#include <algorithm>
#include <exception>
#include <map>
#include <mutex>

#include "indexer/core/check_option.h"
#include "indexer/features/method_registry.h"
#include "indexer/serving/call_deadline.h"
#include "indexer/store/feature_store.h"
#include "query/service/api_convert.h"
#include "query/service/serving_catalogue.h"
#include "query/service/sample_listing.h"

namespace textile::query {
namespace {

// A Search call: OnCancel (client cancel or expired deadline) stops its search.
class SearchReactor : public grpc::ServerUnaryReactor {
 public:
  explicit SearchReactor(std::shared_ptr<StopToken> stop) : stop_(std::move(stop)) {}
  void OnCancel() override { stop_->Cancel(); }
  void OnDone() override { delete this; }

 private:
  std::shared_ptr<StopToken> stop_;
};

// The status with its message cut to kMaxStatusMessage: a message past gRPC's metadata limit
// (8 KiB on the client by default) reaches the caller as RESOURCE_EXHAUSTED instead of the cause.
constexpr size_t kMaxStatusMessage = 1024;
grpc::Status Bounded(const grpc::Status& status) {
  const std::string& message = status.error_message();
  if (message.size() <= kMaxStatusMessage) return status;
  return grpc::Status(status.error_code(), message.substr(0, kMaxStatusMessage) + "... (" +
                                               std::to_string(message.size()) + " characters)");
}

// The status a client reads for a search layer's error: the code of the same name.
grpc::Status ToStatus(const SearchError& e) {
  return grpc::Status(grpc::StatusCode(int(e.code())), e.what());
}

// The searches of one request's zooms (PlanSearches), gathered as they complete; the last to
// complete answers the call. The zooms are kept here: an outcome's plan may be the one an MPI
// shard decoded, which carries none.
class ZoomGather {
 public:
  ZoomGather(std::vector<double> zooms, v1::SearchResponse* response,
             std::function<void(const grpc::Status&)> finish)
      : zooms_(std::move(zooms)), outcomes_(zooms_.size()), left_(zooms_.size()),
        response_(response), finish_(std::move(finish)) {}

  void Done(size_t z, SearchOutcome out) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      outcomes_[z] = std::move(out);
      if (--left_ > 0) return;
    }
    for (const SearchOutcome& o : outcomes_)
      if (o.error) return finish_(ToStatus(*o.error));
    if (outcomes_.size() == 1) {
      const SearchOutcome& o = outcomes_.front();
      FillResponse(o.plan, o.hits, o.counters, o.snapshot, o.search_ms, response_);
    } else {
      Merge();
    }
    finish_(grpc::Status::OK);
  }

 private:
  // Each id at its least distance over the zooms (the unzoomed plan first, so an exact tie keeps
  // zoom 1), the k least of them in HitBefore order.
  void Merge() {
    std::map<std::string, std::pair<Hit, double>> best;
    SearchCounters counters;
    double search_ms = 0;
    for (size_t z = 0; z < outcomes_.size(); ++z) {
      SearchOutcome& o = outcomes_[z];
      for (Hit& hit : o.hits) {
        auto [it, added] = best.try_emplace(hit.id, hit, zooms_[z]);
        if (!added && hit.distance < it->second.first.distance)
          it->second = {std::move(hit), zooms_[z]};
      }
      counters.candidates += o.counters.candidates;
      counters.refined += o.counters.refined;
      counters.scanned += o.counters.scanned;
      counters.boxes += o.counters.boxes;
      counters.clusters_visited += o.counters.clusters_visited;
      counters.clusters_total += o.counters.clusters_total;
      search_ms += o.search_ms;
    }
    std::vector<std::pair<Hit, double>> merged;
    for (auto& [id, entry] : best) merged.push_back(std::move(entry));
    std::sort(merged.begin(), merged.end(),
              [](const auto& a, const auto& b) { return HitBefore(a.first, b.first); });
    const SearchOutcome& front = outcomes_.front();
    if (int(merged.size()) > front.plan.spec.k) merged.resize(front.plan.spec.k);
    std::vector<Hit> hits;
    for (auto& entry : merged) hits.push_back(entry.first);
    FillResponse(front.plan, hits, counters, front.snapshot, search_ms, response_);
    for (size_t i = 0; i < merged.size(); ++i)
      response_->mutable_matches(int(i))->set_scale(merged[i].second);
  }

  std::mutex mutex_;
  const std::vector<double> zooms_;
  std::vector<SearchOutcome> outcomes_;
  size_t left_;
  v1::SearchResponse* response_;
  std::function<void(const grpc::Status&)> finish_;
};

}  // namespace

double ScaleOf(const CatalogueInfo& info, const TableKey& key) {
  auto scale = info.scales.find(key);
  return scale == info.scales.end() ? 1.0 : scale->second;
}

static void FillFusion(const CatalogueInfo& info, std::span<const FusionEntry> entries,
                       google::protobuf::RepeatedPtrField<v1::FusionWeight>* out) {
  for (const FusionEntry& e : entries) {
    const TableKey key = KeyOf(e);
    auto* w = out->Add();
    w->set_method(key.method);
    w->set_data(key.data);
    if (key.transform != Transform::kNone) w->set_transform(ToString(key.transform));
    w->set_weight(e.weight);
    w->set_scale(ScaleOf(info, key));
  }
}

void FillTable(const CatalogueInfo& info, const TableKey& key, const TableInfo& table,
               v1::Table* out) {
  out->set_method(key.method);
  out->set_data(key.data);
  if (key.transform != Transform::kNone) out->set_transform(ToString(key.transform));
  out->set_scale(ScaleOf(info, key));
  out->set_vectors(table.rows);
  out->set_dimensions(table.dims);
  out->set_directional(table.directional);
  out->set_bytes(table.bytes);
}

void ServiceOptions::Check() const {
  CheckOption(threads >= 1, "ServiceOptions", "threads", threads, "at least 1");
  CheckOption(max_queue >= 1, "ServiceOptions", "max_queue", max_queue, "at least 1");
  CheckOption(limits.max_k >= 1, "ServiceOptions", "limits.max_k", limits.max_k, "at least 1");
  CheckOption(limits.max_name >= 1, "ServiceOptions", "limits.max_name", limits.max_name,
              "at least 1");
  CheckOption(limits.max_upload_pixels >= 1, "ServiceOptions", "limits.max_upload_pixels",
              limits.max_upload_pixels, "at least 1");
  CheckOption(max_call_s >= 0, "ServiceOptions", "max_call_s", max_call_s, "0 (none) or more");
}

QueryService::QueryService(SearchEngine& engine, ServiceOptions options)
    : engine_(engine), options_(options),
      featurizer_(options.scratch_dir, options.reconstruct),
      pool_(options.threads, options.max_queue) {}

QueryService::~QueryService() = default;

void AnswerSearch(SearchEngine& engine, const QueryFeaturizer& featurizer,
                  const RequestLimits& limits, const v1::SearchRequest& request,
                  std::shared_ptr<const StopToken> stop, v1::SearchResponse* response,
                  std::function<void(const grpc::Status&)> finish) {
  try {
    if (stop->cancelled()) return finish(grpc::Status(grpc::StatusCode::CANCELLED, "cancelled"));
    if (stop->expired())
      return finish(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "deadline exceeded"));
    const auto info = engine.Info();
    std::vector<SearchPlan> plans;
    PlanSearches(request, *info, featurizer, limits, &plans);
    std::vector<double> zooms;
    for (const SearchPlan& p : plans) zooms.push_back(p.zoom);
    auto gather = std::make_shared<ZoomGather>(std::move(zooms), response, finish);
    for (size_t z = 0; z < plans.size(); ++z)
      engine.Run(std::move(plans[z]), stop,
                 [gather, z](SearchOutcome out) { gather->Done(z, std::move(out)); });
  } catch (const SearchError& e) {
    finish(ToStatus(e));
  } catch (const std::exception& e) {
    finish(grpc::Status(grpc::StatusCode::INTERNAL, std::string("search failed: ") + e.what()));
  }
}

grpc::Status AnswerGetSample(const SearchEngine& engine, const RequestLimits& limits,
                             const v1::GetSampleRequest& request, v1::Sample* response) {
  if (request.id().empty() || request.id().size() > limits.max_name)
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "id is empty or too long");
  std::optional<proto::SampleMeta> meta;
  try {
    meta = engine.GetSample(request.id());
  } catch (const std::exception& e) {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, e.what());
  }
  if (!meta)
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        "sample '" + request.id() + "' is not in the catalogue");
  ToApi(*meta, response);
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* QueryService::Search(grpc::CallbackServerContext* context,
                                               const v1::SearchRequest* request,
                                               v1::SearchResponse* response) {
  auto stop = std::make_shared<StopToken>();
  const auto deadline = serving::CallDeadline(*context, options_.max_call_s);
  if (deadline != std::chrono::steady_clock::time_point::max()) stop->SetDeadline(deadline);
  auto* reactor = new SearchReactor(stop);
  ++searches_;
  auto finish = [this, reactor](const grpc::Status& status) {
    if (!status.ok()) ++errors_;
    reactor->Finish(Bounded(status));
  };
  const bool queued = pool_.TrySubmit([this, request, response, stop, finish] {
    AnswerSearch(engine_, featurizer_, options_.limits, *request, stop, response, finish);
  });
  if (!queued)
    finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        "server busy: " + std::to_string(options_.max_queue) +
                            " searches already queued"));
  return reactor;
}

grpc::ServerUnaryReactor* QueryService::GetSample(grpc::CallbackServerContext* context,
                                                  const v1::GetSampleRequest* request,
                                                  v1::Sample* response) {
  auto* reactor = context->DefaultReactor();
  reactor->Finish(Bounded(AnswerGetSample(engine_, options_.limits, *request, response)));
  return reactor;
}

grpc::ServerUnaryReactor* QueryService::ListSamples(grpc::CallbackServerContext* context,
                                                    const v1::ListSamplesRequest* request,
                                                    v1::ListSamplesResponse* response) {
  auto* reactor = context->DefaultReactor();
  reactor->Finish(AnswerListSamples(engine_, *request, response));
  return reactor;
}

grpc::ServerUnaryReactor* QueryService::ListMethods(grpc::CallbackServerContext* context,
                                                    const v1::ListMethodsRequest*,
                                                    v1::ListMethodsResponse* response) {
  for (const std::string& name : features::kMethodNames.Names()) response->add_methods(name);
  for (const std::string& name : features::kDataTypeNames.Names()) response->add_data_types(name);
  const auto info = engine_.Info();
  for (const auto& [key, table] : info->tables) FillTable(*info, key, table, response->add_tables());
  std::vector<TableKey> loaded;
  for (const auto& [key, table] : info->tables) loaded.push_back(key);
  if (!loaded.empty()) {
    FillFusion(*info, CatalogueDefault(loaded, info->ranking.get()), response->mutable_default_fusion());
    FillFusion(*info, DefaultAlbedoFusion(), response->mutable_plain_image_fusion());
  }
  response->set_default_fusion_source(info->ranking ? "catalogue" : "generic");
  if (info->ranking) {
    response->set_default_fusion_cv_map(info->ranking->cv_map);
    response->set_generic_fusion_cv_map(info->ranking->generic_cv_map);
  }
  auto* reactor = context->DefaultReactor();
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

grpc::ServerUnaryReactor* QueryService::Stats(grpc::CallbackServerContext* context,
                                              const v1::StatsRequest*,
                                              v1::StatsResponse* response) {
  const auto info = engine_.Info();
  response->set_samples(info->samples);
  for (const auto& [key, table] : info->tables) FillTable(*info, key, table, response->add_tables());
  response->set_snapshot(info->sequence);
  response->set_segments(info->segments);
  response->set_ranks(info->ranks);
  response->set_load_s(info->load_s);
  // One process: read now (the catalogue's figure is from its last snapshot); several ranks:
  // the sum the ranks sent at the last catch-up round (every --catch-up-interval).
  response->set_resident_bytes(info->ranks > 1 ? info->resident_bytes : ResidentBytes());
  response->set_bytes_per_sample(info->samples > 0 ? info->memory_bytes / info->samples : 0);
  response->set_searches(searches_.load());
  response->set_search_errors(errors_.load());
  response->set_last_catch_up_unix_ms(info->last_catch_up_unix_ms);
  response->set_catch_ups(info->catch_ups);
  response->set_uptime_s(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count());
  std::vector<TableKey> loaded;
  for (const auto& [key, table] : info->tables) loaded.push_back(key);
  if (!loaded.empty())
    FillFusion(*info, CatalogueDefault(loaded, info->ranking.get()), response->mutable_default_fusion());
  response->set_default_fusion_source(info->ranking ? "catalogue" : "generic");
  auto* reactor = context->DefaultReactor();
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

}  // namespace textile::query
