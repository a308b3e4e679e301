#include "indexer/features/spectrum.h"

#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tuple>

namespace textile::features {
namespace {

// Our own planning calls serialise on this mutex. FFTW's planner is process-global, so we also
// ask FFTW (>= 3.3.5, libfftw3_threads) to lock its planner for everyone else in the process
// (e.g. another module planning its own transforms on another thread).
std::mutex& PlannerMutex() {
  static std::mutex mutex;
  static const bool made_safe = [] {
    fftw_make_planner_thread_safe();
    return true;
  }();
  (void)made_safe;
  return mutex;
}

// Plans live for the process (FFTW plans are cheap to keep; sizes are few).
std::map<std::tuple<int, int, int, int>, fftw_plan>& Cache() {
  static std::map<std::tuple<int, int, int, int>, fftw_plan> cache;
  return cache;
}

std::string Size(int rows, int cols) { return std::to_string(cols) + "x" + std::to_string(rows); }

}  // namespace

fftw_plan FftPlans::R2c(int rows, int cols) {
  std::lock_guard lock(PlannerMutex());
  auto& plan = Cache()[{0, rows, cols, 0}];
  if (plan == nullptr) {
    FftwBuffer<double> in(size_t(rows) * cols);
    FftwBuffer<fftw_complex> out(size_t(rows) * (cols / 2 + 1));
    plan = fftw_plan_dft_r2c_2d(rows, cols, in.data(), out.data(), FFTW_MEASURE);
    if (plan == nullptr)
      throw std::runtime_error("FFTW could not plan a " + Size(rows, cols) + " transform");
  }
  return plan;
}

fftw_plan FftPlans::C2c(int rows, int cols, int sign) {
  std::lock_guard lock(PlannerMutex());
  auto& plan = Cache()[{1, rows, cols, sign}];
  if (plan == nullptr) {
    FftwBuffer<fftw_complex> in(size_t(rows) * cols), out(size_t(rows) * cols);
    plan = fftw_plan_dft_2d(rows, cols, in.data(), out.data(), sign, FFTW_MEASURE);
    if (plan == nullptr)
      throw std::runtime_error("FFTW could not plan a " + Size(rows, cols) + " transform");
  }
  return plan;
}

fftw_plan FftPlans::C2c1d(int n, int sign) {
  std::lock_guard lock(PlannerMutex());
  auto& plan = Cache()[{2, n, 0, sign}];
  if (plan == nullptr) {
    FftwBuffer<fftw_complex> in(n), out(n);
    plan = fftw_plan_dft_1d(n, in.data(), out.data(), sign, FFTW_ESTIMATE);
    if (plan == nullptr)
      throw std::runtime_error("FFTW could not plan a length-" + std::to_string(n) + " transform");
  }
  return plan;
}

}  // namespace textile::features
