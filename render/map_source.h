#pragma once

#include <filesystem>
#include <list>
#include <memory>
#include <mutex>
#include <string>

#include "render/sample_maps.h"

namespace textile::store {
class FeatureStore;
}

namespace textile::render {

// Where a sample's maps come from, by id.
class MapSource {
 public:
  virtual ~MapSource() = default;
  // Throws SampleNotFound for an unknown id, std::runtime_error for unreadable maps.
  virtual std::shared_ptr<const SampleMaps> Load(const std::string& id) = 0;
};

// The feature store's maps, decoded once per sample version and kept (least recently used
// first out) up to a byte budget. Thread-safe.
class StoreMapSource : public MapSource {
 public:
  StoreMapSource(const store::FeatureStore& store, size_t max_bytes = 256u << 20)
      : store_(store), max_bytes_(max_bytes) {}
  std::shared_ptr<const SampleMaps> Load(const std::string& id) override;

 private:
  const store::FeatureStore& store_;
  const size_t max_bytes_;
  std::mutex mutex_;
  std::list<std::shared_ptr<const SampleMaps>> decoded_;  // most recent first
};

// A store that could not be opened: every Load throws store::StoreError with the reason, so a
// server without its store still starts, reports NOT_SERVING and answers each call with the cause.
class UnopenedStoreMapSource : public MapSource {
 public:
  explicit UnopenedStoreMapSource(std::string reason) : reason_(std::move(reason)) {}
  std::shared_ptr<const SampleMaps> Load(const std::string& id) override;

 private:
  std::string reason_;
};

// textile-reconstruct output directories: the id is the directory's path.
class DirectoryMapSource : public MapSource {
 public:
  std::shared_ptr<const SampleMaps> Load(const std::string& id) override;
};

}  // namespace textile::render
