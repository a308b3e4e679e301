#include "render/sample_maps.h"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/store/feature_store.h"
#include "indexer/store/map_codec.h"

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
  for (const char* kind : {"albedo", "normalmap"}) {
    const auto map = store.GetMap(id, kind);
    if (!map) throw MapsUnreadable("sample '" + id + "': no " + kind + " map in the store");
    cv::Mat rgba;
    try {
      rgba = store::DecodeMap(*map);
    } catch (const std::exception& e) {
      throw MapsUnreadable("sample '" + id + "': " + e.what());
    }
    if (std::string(kind) == "albedo") {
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
  auto maps = std::make_shared<SampleMaps>();
  maps->id = dir.string();
  const std::string what = "maps directory " + dir.string() + ": ";
  if (!fs::is_directory(dir)) throw MapsUnreadable(what + "not a directory");
  std::string version;
  for (const char* name : {"albedo.png", "normalmap.png", "maps.json"}) {
    const fs::path path = dir / name;
    std::error_code error;
    const auto time = fs::last_write_time(path, error);
    if (error) throw MapsUnreadable(what + "no " + name + " (textile-reconstruct writes it)");
    version += std::to_string(time.time_since_epoch().count()) + "," +
               std::to_string(fs::file_size(path)) + ";";
  }
  maps->version = version;
  for (const char* name : {"albedo.png", "normalmap.png"}) {
    const cv::Mat image = cv::imread((dir / name).string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) throw MapsUnreadable(what + name + " does not decode");
    if (image.depth() != CV_8U || (image.channels() != 4 && image.channels() != 3))
      throw MapsUnreadable(what + name + " is not 8-bit RGB(A)");
    cv::Mat rgba;
    cv::cvtColor(image, rgba, image.channels() == 4 ? cv::COLOR_BGRA2RGBA : cv::COLOR_BGR2RGBA);
    (std::string(name) == "albedo.png" ? maps->albedo : maps->normalmap) = rgba;
  }
  nlohmann::json json;
  try {
    std::ifstream in(dir / "maps.json");
    json = nlohmann::json::parse(in);
    maps->height_scale = json.at("height_scale_px").get<float>();
    maps->height_offset = json.at("height_offset_px").get<float>();
    if (json.contains("id") && json["id"].is_string() && !json["id"].get<std::string>().empty())
      maps->id = json["id"].get<std::string>();
  } catch (const std::exception& e) {
    throw MapsUnreadable(what + "maps.json: " + e.what());
  }
  CheckMaps(*maps);
  return maps;
}

}  // namespace textile::render
