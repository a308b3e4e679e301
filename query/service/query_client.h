#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>
#include <nlohmann/json.hpp>

#include "indexer/serving/channel_credentials.h"
#include "proto/textile/v1/query.pb.h"

namespace textile::query {

// A channel to one server or, for "HOST:PORT,HOST:PORT,...", to all of them with gRPC's own
// round_robin load balancing (names resolved here, so every address is a subchannel).
// `security`: TLS, client certificate and token (docs/operations.md).
std::shared_ptr<grpc::Channel> MakeChannel(const std::string& servers,
                                           const serving::ClientSecurityOptions& security = {},
                                           int max_message_bytes = 64 << 20);

// The query part of a SearchRequest for a catalogue entry on disk: a plain image file (its
// bytes, uploaded as they are) or a DiLiGenT directory (its images' bytes, light directions and
// intensities as io::ReadPhotometricSample reads them, and mask.png). query_id = id. Throws
// textile::SampleError naming the id.
void SetQueryFromPath(const std::filesystem::path& path, const std::string& id,
                      v1::SearchRequest* request);

// {"query": ID, "matches": [{"id", "class", "distance", "rotation_deg", "scale"}, ...]}: the line
// textile-query --json prints per query.
nlohmann::json ResponseToJson(const std::string& query_id, const v1::SearchResponse& response);

}  // namespace textile::query
