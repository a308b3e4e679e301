#include "indexer/serving/access_log.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace textile::serving {
namespace {

std::string Iso8601(int64_t unix_ms) {
  const std::time_t seconds = unix_ms / 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const size_t n = std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof(text) - n, ".%03dZ", int(unix_ms % 1000));
  return text;
}

}  // namespace

AccessLog::AccessLog(const std::string& path) {
  if (path.empty()) return;
  enabled_ = true;
  if (path == "-") {
    to_stdout_ = true;
    return;
  }
  file_.open(path, std::ios::app);
  if (!file_) throw std::invalid_argument("--access-log: cannot open '" + path + "' for appending");
}

std::string AccessLogLine(const RequestRecord& r, int64_t unix_ms) {
  // nlohmann::ordered_json keeps the documented key order.
  const nlohmann::ordered_json line = {
      {"time", Iso8601(unix_ms)}, {"service", r.service}, {"method", r.method},
      {"peer", r.peer},           {"code", r.code},       {"ms", std::round(r.ms * 1000) / 1000},
      {"bytes", r.bytes},         {"request_id", r.request_id}};
  return line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void AccessLog::Write(const RequestRecord& record) {
  if (!enabled_) return;
  const int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  const std::string line = AccessLogLine(record, now) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  if (to_stdout_)
    std::cout << line << std::flush;
  else
    file_ << line << std::flush;
}

}  // namespace textile::serving
