#include "indexer/store/surface_records.h"

#include <cmath>
#include <map>

#include "indexer/store/feature_store.h"
#include "indexer/store/gpu_maps.h"

namespace textile::store {
namespace {

std::string List(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "'" : ", '") + name + "'";
  return out;
}

int KindType(std::string_view kind) {
  if (kind == kAlbedoKind || kind == kNormalmapKind) return CV_8UC4;
  if (kind == kMaskKind) return CV_8UC1;
  if (kind == kAlbedoLinearKind || kind == kNormalKind) return CV_32FC3;
  if (kind == kHeightKind) return CV_32FC1;
  return -1;  // a kind this build does not write: only DecodeMap's own checks
}

std::string TypeName(int type) {
  return std::string(CV_MAT_DEPTH(type) == CV_32F ? "float32" : "8-bit") + " x " +
         std::to_string(CV_MAT_CN(type));
}

void RequirePositive(const proto::Map& map, const char* field, float value) {
  if (!(std::isfinite(value) && value > 0))
    throw std::runtime_error("map '" + map.kind() + "': " + field + " " + std::to_string(value) +
                             " (must be positive)");
}

}  // namespace

std::vector<std::string> SourceMapKinds(bool has_geometry) {
  std::vector<std::string> kinds = {std::string(kMaskKind), std::string(kAlbedoLinearKind)};
  if (has_geometry) kinds.insert(kinds.end(), {std::string(kNormalKind), std::string(kHeightKind)});
  return kinds;
}

std::vector<std::string> GpuMapKinds() {
  return {std::string(kAlbedoKind), std::string(kNormalmapKind)};
}

std::vector<proto::Map> EncodeSurfaceMaps(const Surface& surface, MapEncoding encoding,
                                          bool float_maps) {
  const GpuMaps gpu = EncodeGpuMaps(surface);
  std::vector<proto::Map> maps;
  maps.push_back(EncodeMap(gpu.albedo_rgba, std::string(kAlbedoKind), encoding));
  maps.back().set_albedo_scale(gpu.albedo_scale);
  maps.push_back(EncodeMap(gpu.normalmap_rgba, std::string(kNormalmapKind), encoding));
  maps.back().set_height_scale(gpu.height_scale);
  maps.back().set_height_offset(gpu.height_offset);
  if (!float_maps) return maps;
  maps.push_back(EncodeMap(surface.mask, std::string(kMaskKind), encoding));
  maps.push_back(EncodeFloatMap(surface.albedo, std::string(kAlbedoLinearKind)));
  if (surface.has_geometry) {
    maps.push_back(EncodeFloatMap(surface.normal, std::string(kNormalKind)));
    maps.push_back(EncodeFloatMap(surface.height, std::string(kHeightKind)));
  }
  return maps;
}

cv::Mat DecodeSampleMap(const proto::SampleMeta& meta, const proto::Map& map) {
  cv::Mat image = DecodeMap(map);
  const int type = KindType(map.kind());
  if (type >= 0 && image.type() != type)
    throw std::runtime_error("map '" + map.kind() + "' is " + TypeName(image.type()) +
                             ", expected " + TypeName(type));
  if (image.cols != meta.width() || image.rows != meta.height())
    throw std::runtime_error("map '" + map.kind() + "' is " + std::to_string(image.cols) + " x " +
                             std::to_string(image.rows) + ", the sample " +
                             std::to_string(meta.width()) + " x " + std::to_string(meta.height()));
  if (map.kind() == kAlbedoKind) RequirePositive(map, "albedo_scale", map.albedo_scale());
  if (map.kind() == kNormalmapKind) RequirePositive(map, "height_scale", map.height_scale());
  return image;
}

Surface DecodeSurface(const proto::SampleMeta& meta, const std::vector<proto::Map>& maps) {
  std::map<std::string, const proto::Map*> by_kind;
  for (const auto& map : maps) by_kind[map.kind()] = &map;
  std::vector<std::string> missing;
  for (const auto& kind : SourceMapKinds(meta.has_geometry()))
    if (!by_kind.count(kind)) missing.push_back(kind);
  if (!missing.empty())
    throw std::runtime_error("no " + List(missing) + " map" + (missing.size() > 1 ? "s" : ""));
  const auto decode = [&](std::string_view kind) {
    return DecodeSampleMap(meta, *by_kind.at(std::string(kind)));
  };
  Surface surface;
  surface.id = meta.id();
  surface.has_geometry = meta.has_geometry();
  surface.albedo = decode(kAlbedoLinearKind);
  surface.mask = decode(kMaskKind);
  if (surface.has_geometry) {
    surface.normal = decode(kNormalKind);
    surface.height = decode(kHeightKind);
    NormalsToGradients(surface.normal, surface.mask, &surface.p, &surface.q, &surface.gradient);
  }
  return surface;
}

Surface LoadSurface(const FeatureStore& store, const std::string& id) {
  const auto meta = store.GetSample(id);
  if (!meta) throw StoreError("feature store " + store.dir().string() + ": no sample '" + id + "'");
  std::vector<proto::Map> maps;
  std::vector<std::string> missing;
  for (const auto& kind : SourceMapKinds(meta->has_geometry())) {
    if (auto map = store.GetMap(id, kind))
      maps.push_back(std::move(*map));
    else
      missing.push_back(kind);
  }
  if (!missing.empty())
    throw StoreError("sample '" + id + "': the store holds no " + List(missing) +
                     " map record" + (missing.size() > 1 ? "s" : "") +
                     " (a store written by a textile-index without float surface maps; re-index "
                     "it with --force to export surfaces)");
  try {
    return DecodeSurface(*meta, maps);
  } catch (const std::exception& e) {
    throw StoreError("sample '" + id + "': " + e.what());
  }
}

}  // namespace textile::store
