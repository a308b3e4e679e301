#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>

#include "proto/textile/v1/query.grpc.pb.h"
#include "query/search/query_featurizer.h"
#include "query/service/search_engine.h"
#include "query/service/worker_pool.h"

namespace textile::query {

struct ServiceOptions {
  RequestLimits limits;
  int threads = 2;          // searches (and upload featurising) at a time
  size_t max_queue = 256;   // waiting searches beyond which Search answers RESOURCE_EXHAUSTED
  std::filesystem::path scratch_dir = std::filesystem::temp_directory_path();
  photometric::ReconstructOptions reconstruct;  // for uploaded captures
  double max_call_s = 0;    // a search stops this long after it arrived, whatever the client's deadline (0: none)

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

// textile.v1.QueryService on gRPC's callback API: Search plans the request and runs it on a
// bounded worker pool (no gRPC thread blocks on a search); a cancelled or expired call stops
// its search between clusters (CANCELLED, DEADLINE_EXCEEDED). Every failure is a status, never
// a crash: the server keeps serving.
class QueryService final : public v1::QueryService::CallbackService {
 public:
  QueryService(SearchEngine& engine, ServiceOptions options);
  ~QueryService() override;  // finishes the queued searches

  grpc::ServerUnaryReactor* Search(grpc::CallbackServerContext* context,
                                   const v1::SearchRequest* request,
                                   v1::SearchResponse* response) override;
  grpc::ServerUnaryReactor* GetSample(grpc::CallbackServerContext* context,
                                      const v1::GetSampleRequest* request,
                                      v1::Sample* response) override;
  grpc::ServerUnaryReactor* ListSamples(grpc::CallbackServerContext* context,
                                        const v1::ListSamplesRequest* request,
                                        v1::ListSamplesResponse* response) override;
  grpc::ServerUnaryReactor* ListMethods(grpc::CallbackServerContext* context,
                                        const v1::ListMethodsRequest* request,
                                        v1::ListMethodsResponse* response) override;
  grpc::ServerUnaryReactor* Stats(grpc::CallbackServerContext* context,
                                  const v1::StatsRequest* request,
                                  v1::StatsResponse* response) override;

 private:
  SearchEngine& engine_;
  ServiceOptions options_;
  QueryFeaturizer featurizer_;
  std::atomic<int64_t> searches_{0};
  std::atomic<int64_t> errors_{0};
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  WorkerPool pool_;  // last: destroyed (drained) first
};

void FillTable(const TableKey& key, const TableInfo& table, v1::Table* out);

// What a Search call does once the worker pool runs it, without gRPC (the handler's body, also
// driven by tests/fuzz/query_request_fuzzer.cc): the request validated and planned on the
// engine's catalogue (PlanSearches: one plan per query zoom of an upload), run on the engine
// (ResolveStoredQuery, FinishPlan, Search), the zooms' matches merged by id at their least
// distance, the response filled; `finish` gets the call's status exactly once. An exception the plan or
// the search did not expect becomes INTERNAL.
void AnswerSearch(SearchEngine& engine, const QueryFeaturizer& featurizer,
                  const RequestLimits& limits, const v1::SearchRequest& request,
                  std::shared_ptr<const StopToken> stop, v1::SearchResponse* response,
                  std::function<void(const grpc::Status&)> finish);
// A GetSample call: INVALID_ARGUMENT for an empty or too long id, NOT_FOUND for one not stored,
// UNAVAILABLE when the store cannot be read.
grpc::Status AnswerGetSample(const SearchEngine& engine, const RequestLimits& limits,
                             const v1::GetSampleRequest& request, v1::Sample* response);

}  // namespace textile::query
