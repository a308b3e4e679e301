#include "indexer/index/idle_wait.h"

#include <chrono>
#include <thread>

namespace textile::index {

void IdleBackoff::Sleep() {
  std::this_thread::sleep_for(std::chrono::microseconds(us_));
  Grow();
}

void WaitIdle(MPI_Request* request, MPI_Status* status) {
  IdleBackoff backoff;
  for (int done = 0;;) {
    MPI_Test(request, &done, status);
    if (done) return;
    backoff.Sleep();
  }
}

void BcastIdle(void* data, int count, MPI_Datatype type, int root, MPI_Comm comm) {
  MPI_Request request;
  MPI_Ibcast(data, count, type, root, comm, &request);
  WaitIdle(&request);
}

void AllreduceIdle(const void* in, void* out, int count, MPI_Datatype type, MPI_Op op,
                   MPI_Comm comm) {
  MPI_Request request;
  MPI_Iallreduce(in, out, count, type, op, comm, &request);
  WaitIdle(&request);
}

void ReduceIdle(const void* in, void* out, int count, MPI_Datatype type, MPI_Op op, int root,
                MPI_Comm comm) {
  MPI_Request request;
  MPI_Ireduce(in, out, count, type, op, root, comm, &request);
  WaitIdle(&request);
}

}  // namespace textile::index
