#pragma once

#include <cstdint>
#include <fstream>
#include <mutex>
#include <string>

namespace textile::serving {

// One finished request as the access log and the metrics see it.
struct RequestRecord {
  std::string service;     // gRPC: the service's full name ("textile.v1.QueryService"); HTTP: "http"
  std::string method;      // gRPC: the method ("Search"); HTTP: the route ("GET /api/samples/{id}")
  std::string peer;        // the caller's address as the transport reports it
  std::string code;        // gRPC: the status code's name ("OK", "NOT_FOUND"); HTTP: the status ("200")
  double ms = 0;           // from the call's arrival to its status
  int64_t bytes = 0;       // response bytes (gRPC: the serialised messages; HTTP: the body)
  std::string request_id;  // also sent back: gRPC initial metadata / HTTP header "x-request-id"
};

// --access-log FILE|-: one JSON object per line and request, {"time" (UTC, ISO 8601 with
// milliseconds), "service", "method", "peer", "code", "ms", "bytes", "request_id"}, appended to
// FILE or written to stdout for "-"; each line is flushed as it is written. Thread-safe.
class AccessLog {
 public:
  // Empty path: no log (Write does nothing). Throws std::invalid_argument naming the file when
  // it cannot be opened for appending.
  explicit AccessLog(const std::string& path);
  bool enabled() const { return enabled_; }
  void Write(const RequestRecord& record);

 private:
  bool enabled_ = false;
  bool to_stdout_ = false;
  std::mutex mutex_;
  std::ofstream file_;
};

// The access log's line for a record at `unix_ms` (without the newline).
std::string AccessLogLine(const RequestRecord& record, int64_t unix_ms);

}  // namespace textile::serving
