#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <mpi.h>

namespace textile::query {

// What rank 0 tells the shard ranks to do next (BroadcastCommand).
enum ShardCommand : int64_t { kCatchUp = 1, kSearch = 2, kStop = 3 };

// The byte messages the shards exchange. Each throws std::runtime_error when MPI fails or a
// message passes 2 GiB.
void CheckMpi(int code, const char* what);
int MpiCount(size_t bytes);
// Completes a request without keeping a core busy (see the .cc).
void WaitPolling(MPI_Request* request);
// The command every rank waits for; rank 0's `command` is returned on every rank.
int64_t BroadcastCommand(MPI_Comm comm, int64_t command);
// Rank 0's bytes on every rank.
std::string BroadcastBytes(MPI_Comm comm, std::string bytes);
// Every rank's `mine`, in rank order, on every rank (all) or on rank 0 (root_only; empty
// elsewhere).
std::vector<std::string> GatherBytes(MPI_Comm comm, const std::string& mine, bool root_only);

}  // namespace textile::query
