#pragma once

#include <grpcpp/support/status.h>

#include "proto/textile.pb.h"
#include "proto/textile/v1/query.pb.h"
#include "query/service/search_engine.h"

namespace textile::query {

constexpr int kDefaultListLimit = 50;
constexpr int kMaxListLimit = 1000;

// A ListSamples call: the samples [offset, offset + limit) in id order, without their tables,
// and the count stored. INVALID_ARGUMENT for a negative offset or a limit outside 0..1000,
// UNAVAILABLE when the store cannot be read.
grpc::Status AnswerListSamples(const SearchEngine& engine, const v1::ListSamplesRequest& request,
                               v1::ListSamplesResponse* response);

}  // namespace textile::query
