#pragma once

#include <cstdint>
#include <vector>

#include "proto/query_shard.pb.h"
#include "query/search/search_plan.h"
#include "query/search/searcher.h"
#include "query/service/search_engine.h"
#include "query/tables/snapshot.h"

namespace textile::query {

// The shard messages of the MPI engine (proto/query_shard.proto) to and from the search types.

// A plan as rank 0 broadcasts it, numbered `id` within its batch; the time left to its deadline
// travels as remaining_ms.
void EncodeShardQuery(const SearchPlan& plan, uint64_t id, const StopToken& stop,
                      proto::ShardQuery* q);
SearchPlan DecodeShardQuery(const proto::ShardQuery& q);
// Every stored vector of the sample at `where` (a stored query's vectors, from its rank).
void AddStoredVectors(const Snapshot& snapshot, const SampleLocation& where,
                      google::protobuf::RepeatedPtrField<proto::ShardVector>* out);
// One rank's catalogue figures; rank 0 adds every rank's into the service's.
proto::ShardStats EncodeShardStats(const CatalogueInfo& info);
void AddShardStats(const proto::ShardStats& stats, CatalogueInfo* info);
// One rank's answer to query `id` of a batch.
void EncodeShardResult(const SearchOutcome& outcome, uint64_t id, proto::ShardResult* result);
// Every rank's answer to query `query` merged into *out (its plan kept): the top k in HitBefore
// order, the first error, the counters summed, the slowest rank's time.
void MergeShardResults(const std::vector<proto::ShardReply>& replies, int query,
                       SearchOutcome* out);

}  // namespace textile::query
