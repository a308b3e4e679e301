#include "render/sample_maps.h"

#include <cmath>
#include <string_view>

#include "indexer/io/surface_io.h"
#include "indexer/store/feature_store.h"
#include "indexer/store/gpu_maps.h"
#include "indexer/store/surface_records.h"

namespace textile::render {
namespace fs = std::filesystem;

void CheckMaps(const SampleMaps& maps) {
  const std::string what = "sample '" + maps.id + "': ";
  if (maps.albedo.type() != CV_8UC4 || maps.normalmap.type() != CV_8UC4)
    throw MapsUnreadable(what + "maps must be 8-bit RGBA");
  if (maps.albedo.size() != maps.normalmap.size())
    throw MapsUnreadable(what + "albedo " + std::to_string(maps.albedo.cols) + "x" +
                             std::to_string(maps.albedo.rows) + " and normalmap " +
                             std::to_string(maps.normalmap.cols) + "x" +
                             std::to_string(maps.normalmap.rows) + " differ in size");
  if (maps.albedo.empty()) throw MapsUnreadable(what + "maps are empty");
  if (!(maps.height_scale >= 0) || !std::isfinite(maps.height_offset))
    throw MapsUnreadable(what + "bad height scale or offset");
}

std::shared_ptr<const SampleMaps> LoadMapsFromStore(const store::FeatureStore& store,
                                                    const std::string& id) {
  const auto meta = store.GetSample(id);
  if (!meta) throw SampleNotFound("sample '" + id + "' is not in the store " + store.dir().string());
  auto maps = std::make_shared<SampleMaps>();
  maps->id = id;
  maps->version = meta->content_hash() + "/" + std::to_string(meta->indexed_unix_ms());
  for (const std::string_view kind : {store::kAlbedoKind, store::kNormalmapKind}) {
    const auto map = store.GetMap(id, std::string(kind));
    if (!map) throw MapsUnreadable("sample '" + id + "': no " + std::string(kind) + " map in the store");
    cv::Mat rgba;
    try {
      rgba = store::DecodeSampleMap(*meta, *map);  // PNG or raw, checked against the sample
    } catch (const std::exception& e) {
      throw MapsUnreadable("sample '" + id + "': " + e.what());
    }
    if (kind == store::kAlbedoKind) {
      maps->albedo = rgba;
    } else {
      maps->normalmap = rgba;
      maps->height_scale = map->height_scale();
      maps->height_offset = map->height_offset();
    }
  }
  CheckMaps(*maps);
  return maps;
}

std::shared_ptr<const SampleMaps> LoadMapsFromDirectory(const fs::path& dir) {
  const std::string what = "maps directory " + dir.string() + ": ";
  if (!fs::is_directory(dir)) throw MapsUnreadable(what + "not a directory");
  auto maps = std::make_shared<SampleMaps>();
  maps->id = dir.string();
  // The files' sizes and times: a rewritten directory is another version.
  for (const std::string_view name : io::kSurfaceFiles) {
    std::error_code error;
    const auto time = fs::last_write_time(dir / name, error);
    if (!error)
      maps->version += std::to_string(time.time_since_epoch().count()) + "," +
                       std::to_string(fs::file_size(dir / name, error)) + ";";
  }
  // The one reader of the layout, and the GPU maps exactly as the writer made albedo.png and
  // normalmap.png from the same surface.
  store::GpuMaps gpu;
  try {
    gpu = store::EncodeGpuMaps(io::ReadSurface(dir, dir.filename().string()));
  } catch (const std::exception& e) {
    throw MapsUnreadable(what + e.what());
  }
  maps->albedo = gpu.albedo_rgba;
  maps->normalmap = gpu.normalmap_rgba;
  maps->height_scale = gpu.height_scale;
  maps->height_offset = gpu.height_offset;
  CheckMaps(*maps);
  return maps;
}

}  // namespace textile::render
