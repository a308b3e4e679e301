#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "proto/textile/v1/render.pb.h"

namespace textile::render {

// Finished responses by request key (the scene's canonical text and the maps' identity, so a
// re-indexed sample misses): identical requests are answered without rendering. Least recently
// used entries go first once the PNG bytes exceed the budget. Thread-safe.
class RenderCache {
 public:
  explicit RenderCache(size_t max_bytes) : max_bytes_(max_bytes) {}

  std::shared_ptr<const v1::RenderResponse> Get(const std::string& key);
  void Put(const std::string& key, std::shared_ptr<const v1::RenderResponse> response);

  struct Stats {
    size_t entries = 0, bytes = 0, hits = 0, misses = 0;
  };
  Stats stats() const;

 private:
  using Entry = std::pair<std::string, std::shared_ptr<const v1::RenderResponse>>;
  const size_t max_bytes_;
  mutable std::mutex mutex_;
  std::list<Entry> entries_;  // most recent first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  size_t bytes_ = 0, hits_ = 0, misses_ = 0;
};

}  // namespace textile::render
