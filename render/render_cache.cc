#include "render/render_cache.h"

namespace textile::render {

std::shared_ptr<const v1::RenderResponse> RenderCache::Get(const std::string& key) {
  std::lock_guard lock(mutex_);
  const auto it = index_.find(key);
  if (it == index_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  entries_.splice(entries_.begin(), entries_, it->second);
  return it->second->second;
}

void RenderCache::Put(const std::string& key, std::shared_ptr<const v1::RenderResponse> response) {
  const size_t size = response->png().size() + key.size();
  if (size > max_bytes_) return;
  std::lock_guard lock(mutex_);
  if (const auto it = index_.find(key); it != index_.end()) {
    bytes_ -= it->second->second->png().size() + key.size();
    entries_.erase(it->second);
    index_.erase(it);
  }
  entries_.emplace_front(key, std::move(response));
  index_[key] = entries_.begin();
  bytes_ += size;
  while (bytes_ > max_bytes_) {
    const Entry& last = entries_.back();
    bytes_ -= last.second->png().size() + last.first.size();
    index_.erase(last.first);
    entries_.pop_back();
  }
}

RenderCache::Stats RenderCache::stats() const {
  std::lock_guard lock(mutex_);
  return {entries_.size(), bytes_, hits_, misses_};
}

}  // namespace textile::render
