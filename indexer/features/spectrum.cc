#include "indexer/features/spectrum.h"

#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tuple>

#include "indexer/core/fftw_planner.h"

namespace textile::features {
namespace {

// The plan cache's lock. Planning itself is also serialised process-wide, with every other
// module's planning, by FFTW's planner lock (core/fftw_planner.h); this one only guards Cache().
std::mutex& CacheMutex() {
  MakeFftwPlannerThreadSafe();
  static std::mutex mutex;
  return mutex;
}

// Plans live for the process (FFTW plans are cheap to keep; sizes are few). The map is never
// destroyed: destroyed at exit it would leave the plans unreachable before LeakSanitizer's exit
// check, which then reports them (the query_request fuzzer did).
std::map<std::tuple<int, int, int, int>, fftw_plan>& Cache() {
  static auto* cache = new std::map<std::tuple<int, int, int, int>, fftw_plan>();
  return *cache;
}

std::string Size(int rows, int cols) { return std::to_string(cols) + "x" + std::to_string(rows); }

}  // namespace

fftw_plan FftPlans::R2c(int rows, int cols) {
  std::lock_guard lock(CacheMutex());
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
  std::lock_guard lock(CacheMutex());
  auto& plan = Cache()[{1, rows, cols, sign}];
  if (plan == nullptr) {
    FftwBuffer<fftw_complex> in(size_t(rows) * cols), out(size_t(rows) * cols);
    plan = fftw_plan_dft_2d(rows, cols, in.data(), out.data(), sign, FFTW_MEASURE);
    if (plan == nullptr)
      throw std::runtime_error("FFTW could not plan a " + Size(rows, cols) + " transform");
  }
  return plan;
}

fftw_plan FftPlans::R2c1d(int n) {
  std::lock_guard lock(CacheMutex());
  auto& plan = Cache()[{3, n, 0, 0}];
  if (plan == nullptr) {
    FftwBuffer<double> in(n);
    FftwBuffer<fftw_complex> out(n / 2 + 1);
    plan = fftw_plan_dft_r2c_1d(n, in.data(), out.data(), FFTW_ESTIMATE);
    if (plan == nullptr)
      throw std::runtime_error("FFTW could not plan a length-" + std::to_string(n) + " transform");
  }
  return plan;
}

fftw_plan FftPlans::C2r1d(int n) {
  std::lock_guard lock(CacheMutex());
  auto& plan = Cache()[{4, n, 0, 0}];
  if (plan == nullptr) {
    FftwBuffer<fftw_complex> in(n / 2 + 1);
    FftwBuffer<double> out(n);
    plan = fftw_plan_dft_c2r_1d(n, in.data(), out.data(), FFTW_ESTIMATE);
    if (plan == nullptr)
      throw std::runtime_error("FFTW could not plan a length-" + std::to_string(n) + " transform");
  }
  return plan;
}

}  // namespace textile::features
