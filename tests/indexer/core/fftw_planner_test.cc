// The process's one FFTW planner lock (core/fftw_planner.h): planning and destroying plans from
// many threads at once, as the feature extractor (FFTW_MEASURE, cached plans) and the
// photometric integrators (FFTW_ESTIMATE, planned and destroyed per call) do. Without the lock
// FFTW's planner corrupts its hash table: wrong transforms, crashes or hangs.
#include "indexer/core/fftw_planner.h"

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include <fftw3.h>
#include <gtest/gtest.h>

namespace textile {
namespace {

// A length-n real-to-complex transform of a cosine of frequency k: all energy in bin k.
bool TransformOk(int n, int k, unsigned flags) {
  double* in = fftw_alloc_real(n);
  fftw_complex* out = fftw_alloc_complex(n / 2 + 1);
  const fftw_plan plan = fftw_plan_dft_r2c_1d(n, in, out, flags);  // flags may overwrite in
  bool ok = plan != nullptr;
  if (ok) {
    for (int i = 0; i < n; ++i) in[i] = std::cos(2 * M_PI * k * i / n);
    fftw_execute(plan);
    for (int b = 0; b <= n / 2; ++b) {
      const double expected = b == k ? n / 2.0 : 0.0;
      ok = ok && std::abs(out[b][0] - expected) < 1e-9 * n && std::abs(out[b][1]) < 1e-9 * n;
    }
    fftw_destroy_plan(plan);
  }
  fftw_free(in);
  fftw_free(out);
  return ok;
}

TEST(FftwPlanner, ConcurrentPlanningAndDestructionGiveCorrectTransforms) {
  MakeFftwPlannerThreadSafe();
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 6; ++t) {
    threads.emplace_back([t, &failures] {
      MakeFftwPlannerThreadSafe();  // idempotent, from any thread
      for (int i = 0; i < 40; ++i) {
        const int n = 16 + 2 * ((t * 40 + i) % 23);  // new sizes keep the planner busy
        const unsigned flags = (t % 2 ? FFTW_MEASURE : FFTW_ESTIMATE);
        if (!TransformOk(n, 1 + i % (n / 2 - 1), flags)) ++failures;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
}

}  // namespace
}  // namespace textile
