#include "render/map_source.h"

#include "indexer/store/feature_store.h"

namespace textile::render {

std::shared_ptr<const SampleMaps> StoreMapSource::Load(const std::string& id) {
  const auto meta = store_.GetSample(id);
  if (!meta) throw SampleNotFound("sample '" + id + "' is not in the store " + store_.dir().string());
  const std::string version = meta->content_hash() + "/" + std::to_string(meta->indexed_unix_ms());
  {
    std::lock_guard lock(mutex_);
    for (auto it = decoded_.begin(); it != decoded_.end(); ++it) {
      if ((*it)->id == id && (*it)->version == version) {
        decoded_.splice(decoded_.begin(), decoded_, it);
        return decoded_.front();
      }
    }
  }
  std::shared_ptr<const SampleMaps> maps = LoadMapsFromStore(store_, id);
  std::lock_guard lock(mutex_);
  decoded_.push_front(maps);
  size_t bytes = 0;
  for (auto it = decoded_.begin(); it != decoded_.end();) {
    bytes += (*it)->bytes();
    it = bytes > max_bytes_ && it != decoded_.begin() ? decoded_.erase(it) : std::next(it);
  }
  return maps;
}

std::shared_ptr<const SampleMaps> UnopenedStoreMapSource::Load(const std::string& id) {
  throw store::StoreError(reason_ + " (sample '" + id + "')");
}

std::shared_ptr<const SampleMaps> DirectoryMapSource::Load(const std::string& id) {
  return LoadMapsFromDirectory(id);
}

}  // namespace textile::render
