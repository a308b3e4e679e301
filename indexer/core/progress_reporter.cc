#include "indexer/core/progress_reporter.h"

#include <cmath>
#include <utility>

namespace textile {

ProgressReporter::ProgressReporter(std::string program, int64_t total, std::FILE* out,
                                   std::chrono::milliseconds interval)
    : program_(std::move(program)),
      total_(total),
      out_(out),
      interval_(interval),
      start_(Clock::now()),
      last_print_(start_) {}

void ProgressReporter::Add(bool failed, bool skipped) {
  ++done_;
  failed_ += failed;
  skipped_ += skipped;
}

double ProgressReporter::elapsed_s() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

std::string ProgressReporter::Line() const {
  const double elapsed = elapsed_s();
  const double rate = elapsed > 0 ? done_ / elapsed : 0;
  const double eta = rate > 0 ? (total_ - done_) / rate : NAN;
  const std::string eta_text =
      std::isfinite(eta) ? std::to_string(static_cast<long long>(std::ceil(eta))) + " s" : "-";
  char line[512];
  std::snprintf(line, sizeof(line),
                "%s: %lld/%lld samples (%.1f%%), %.2f samples/s, ETA %s, %lld failed, %lld skipped",
                program_.c_str(), static_cast<long long>(done_), static_cast<long long>(total_),
                total_ > 0 ? 100.0 * done_ / total_ : 100.0, rate, eta_text.c_str(),
                static_cast<long long>(failed_), static_cast<long long>(skipped_));
  return line;
}

void ProgressReporter::MaybePrint() {
  if (Clock::now() - last_print_ < interval_) return;
  PrintNow();
}

void ProgressReporter::PrintNow() {
  last_print_ = Clock::now();
  std::fprintf(out_, "%s\n", Line().c_str());
  std::fflush(out_);
}

}  // namespace textile
