#pragma once

#include <mpi.h>

namespace textile::index {

// Waiting without taking a core. Open MPI's blocking calls (MPI_Recv, MPI_Wait, the
// collectives) poll its progress engine flat out until the message arrives, and
// mpi_yield_when_idle only adds a sched_yield to each round: on a machine with as many cores as
// ranks, a rank that waits for rank 0 takes a core from the ranks that compute (docs/indexing.md,
// "Work distribution"). So the job's waits test with growing sleeps instead: 50 us after the last
// event, doubling to 1 ms while nothing happens (at most ~1,000 wake-ups a second when idle).
class IdleBackoff {
 public:
  static constexpr int kMinUs = 50;
  static constexpr int kMaxUs = 1000;

  explicit IdleBackoff(int max_us = kMaxUs) : max_us_(max_us) {}
  int us() const { return us_; }
  void Reset() { us_ = kMinUs; }
  void Grow() { us_ = us_ * 2 < max_us_ ? us_ * 2 : max_us_; }
  void Sleep();  // sleeps us(), then Grow()

 private:
  int max_us_;
  int us_ = kMinUs;
};

// MPI_Wait that sleeps (IdleBackoff) between MPI_Tests.
void WaitIdle(MPI_Request* request, MPI_Status* status = MPI_STATUS_IGNORE);

// The collectives the job uses between its phases, each a non-blocking call and WaitIdle.
void BcastIdle(void* data, int count, MPI_Datatype type, int root, MPI_Comm comm);
void AllreduceIdle(const void* in, void* out, int count, MPI_Datatype type, MPI_Op op,
                   MPI_Comm comm);
void ReduceIdle(const void* in, void* out, int count, MPI_Datatype type, MPI_Op op, int root,
                MPI_Comm comm);

}  // namespace textile::index
