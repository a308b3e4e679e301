#include "query/service/mpi_collectives.h"

#include <chrono>
#include <climits>
#include <stdexcept>
#include <thread>

namespace textile::query {

// Completes a request without keeping a core busy: Open MPI's blocking calls poll, and a rank
// waiting for rank 0's next command would otherwise spin for as long as the service is idle.
void WaitPolling(MPI_Request* request) {
  for (int spins = 0;; ++spins) {
    int done = 0;
    MPI_Test(request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    if (spins > 100) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

void CheckMpi(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI ") + what + " failed");
}

int MpiCount(size_t bytes) {
  if (bytes > size_t(INT_MAX)) throw std::runtime_error("MPI message over 2 GiB");
  return int(bytes);
}

// The command every rank waits for; rank 0 sends it.
int64_t BroadcastCommand(MPI_Comm comm, int64_t command) {
  MPI_Request request;
  CheckMpi(MPI_Ibcast(&command, 1, MPI_INT64_T, 0, comm, &request), "Ibcast");
  WaitPolling(&request);
  return command;
}

std::string BroadcastBytes(MPI_Comm comm, std::string bytes) {
  int64_t size = int64_t(bytes.size());
  CheckMpi(MPI_Bcast(&size, 1, MPI_INT64_T, 0, comm), "Bcast");
  bytes.resize(size_t(size));
  CheckMpi(MPI_Bcast(bytes.data(), MpiCount(bytes.size()), MPI_BYTE, 0, comm), "Bcast");
  return bytes;
}

// Every rank's `mine`, in rank order, on every rank (all) or on rank 0 (root_only).
std::vector<std::string> GatherBytes(MPI_Comm comm, const std::string& mine, bool root_only) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int count = MpiCount(mine.size());
  std::vector<int> counts(size), offsets(size);
  if (root_only)
    CheckMpi(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm), "Gather");
  else
    CheckMpi(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm), "Allgather");
  size_t total = 0;
  for (int r = 0; r < size; ++r) {
    offsets[r] = MpiCount(total);
    total += size_t(counts[r]);
  }
  std::string all(root_only && rank != 0 ? 0 : total, '\0');
  if (root_only)
    CheckMpi(MPI_Gatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(),
                      MPI_BYTE, 0, comm),
          "Gatherv");
  else
    CheckMpi(MPI_Allgatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(),
                         MPI_BYTE, comm),
          "Allgatherv");
  std::vector<std::string> out;
  if (root_only && rank != 0) return out;
  for (int r = 0; r < size; ++r) out.push_back(all.substr(size_t(offsets[r]), size_t(counts[r])));
  return out;
}

}  // namespace textile::query
