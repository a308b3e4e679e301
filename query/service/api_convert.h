#pragma once

#include "proto/textile.pb.h"
#include "proto/textile/v1/query.pb.h"

// The one place the store's messages (proto/textile.proto, what the indexer writes) become the
// public API's (proto/textile/v1): the two are separate so the store's schema can change without
// changing what clients read.
namespace textile::query {

void ToApi(const proto::ReconstructionQuality& quality, v1::ReconstructionQuality* out);
// A stored sample as GetSample answers it: its metadata, quality, light count and the tables its
// features fill.
void ToApi(const proto::SampleMeta& meta, v1::Sample* out);

}  // namespace textile::query
