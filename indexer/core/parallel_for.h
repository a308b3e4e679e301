#pragma once

#include <cstddef>
#include <functional>

namespace textile {

// Runs fn(i) for every i in [0, n) on min(threads, n) threads, the calling thread one of them,
// each taking the next index in turn; returns when all have finished. The first exception fn
// throws is rethrown here once every thread has stopped (no index is started after it).
void ParallelFor(size_t n, int threads, const std::function<void(size_t)>& fn);

}  // namespace textile
