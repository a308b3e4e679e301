#include "tests/testing/render_maps.h"

#include <functional>
#include <string_view>

#include "indexer/store/feature_store.h"
#include "indexer/store/gpu_maps.h"
#include "indexer/store/surface_records.h"
#include "tests/testing/procedural_texture.h"

namespace textile::testing {

Surface ProceduralSurface(uint32_t seed, int size, double height_gain, const std::string& id) {
  ProceduralTexture texture = RandomTexture(seed);
  for (Wave& w : texture.height) w.amplitude *= height_gain;
  return RenderTexture(texture, size, size, 0, id);
}

render::SampleMaps MapsOf(const Surface& surface) {
  const store::GpuMaps gpu = store::EncodeGpuMaps(surface);
  render::SampleMaps maps;
  maps.id = surface.id;
  // The renderer keeps textures by key: a version from the bytes keeps different maps apart.
  const std::string_view a(reinterpret_cast<const char*>(gpu.albedo_rgba.data), gpu.albedo_rgba.total() * 4);
  const std::string_view n(reinterpret_cast<const char*>(gpu.normalmap_rgba.data), gpu.normalmap_rgba.total() * 4);
  maps.version = std::to_string(std::hash<std::string_view>{}(a)) + "-" +
                 std::to_string(std::hash<std::string_view>{}(n));
  maps.albedo = gpu.albedo_rgba;
  maps.normalmap = gpu.normalmap_rgba;
  maps.height_scale = gpu.height_scale;
  maps.height_offset = gpu.height_offset;
  return maps;
}

void CommitSurface(store::FeatureStore& store, const Surface& surface, bool raw_maps) {
  store::SampleRecords records;
  records.meta.set_id(surface.id);
  records.meta.set_content_hash("test-" + surface.id);
  records.meta.set_width(surface.width());
  records.meta.set_height(surface.height_px());
  records.meta.set_has_geometry(surface.has_geometry);
  records.maps = store::EncodeSurfaceMaps(surface, raw_maps ? store::MapEncoding::kRaw : store::MapEncoding::kPng);
  store.Commit(std::move(records));
}

}  // namespace textile::testing
