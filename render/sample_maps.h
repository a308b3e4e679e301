#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

namespace textile::store {
class FeatureStore;
}

namespace textile::render {

// A sample the render worker was asked for does not exist (gRPC NOT_FOUND).
class SampleNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A sample's maps are missing, corrupt or inconsistent (gRPC DATA_LOSS for stored maps).
class MapsUnreadable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The GPU maps of one sample (docs/design.md, "The surface"; indexer/store/gpu_maps.h), RGBA8, row
// 0 at the top: albedo rgb (255 = 1.0) + gloss in a; normalmap rgb = (n + 1) * 127.5 + height in a,
// the height in pixels being height_offset + height_scale * a / 255.
struct SampleMaps {
  std::string id;
  std::string version;  // changes whenever the maps may have: content hash and index time, or file times
  cv::Mat albedo;       // CV_8UC4
  cv::Mat normalmap;    // CV_8UC4, same size
  float height_scale = 1;
  float height_offset = 0;

  std::string key() const { return id + "@" + version; }
  size_t bytes() const { return albedo.total() * 4 + normalmap.total() * 4; }
};

// From the feature store's maps column family (PNG or raw RGBA8 Maps). Throws SampleNotFound for
// an unknown id and MapsUnreadable naming the sample for missing or corrupt maps.
std::shared_ptr<const SampleMaps> LoadMapsFromStore(const store::FeatureStore& store,
                                                    const std::string& id);

// From a textile-reconstruct output directory (io::ReadSurface, docs/formats.md),
// encoded as its albedo.png and normalmap.png are (store::EncodeGpuMaps). Throws MapsUnreadable
// naming the directory and the file.
std::shared_ptr<const SampleMaps> LoadMapsFromDirectory(const std::filesystem::path& dir);

// Checks the pair: both CV_8UC4 and of one size; throws MapsUnreadable naming the sample.
void CheckMaps(const SampleMaps& maps);

}  // namespace textile::render
