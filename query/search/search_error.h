#pragma once

#include <stdexcept>
#include <string>

namespace textile::query {

// Why a search was refused or did not finish. The numbers are those of the canonical status
// codes (google.rpc.Code), so the shard messages between MPI ranks carry them as they are and
// the service answers each with the gRPC status code of the same name.
enum class SearchErrorCode {
  kCancelled = 1,
  kInvalidArgument = 3,
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kResourceExhausted = 8,
  kUnavailable = 14,
};

// The search layer's error: thrown by the planning steps (PlanSearch, ResolveStoredQuery,
// FinishPlan) and carried by a search's outcome. what() is the message the client reads: it names
// the bad field, table or sample and the cause.
class SearchError : public std::runtime_error {
 public:
  SearchError(SearchErrorCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  SearchErrorCode code() const { return code_; }

 private:
  SearchErrorCode code_;
};

}  // namespace textile::query
