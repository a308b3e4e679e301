#include "indexer/io/surface_writer.h"

#include <stdexcept>

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "indexer/store/gpu_maps.h"
#include "indexer/io/npy.h"

namespace textile::io {
namespace fs = std::filesystem;

void WriteSurface(const Surface& surface, const fs::path& dir) {
  const fs::path staging = dir / ".partial";
  fs::remove_all(staging);
  fs::create_directories(staging);
  WriteNpy(staging / "albedo.npy", surface.albedo);
  std::vector<std::string> names = {"albedo.npy", "albedo.png", "normalmap.png"};
  if (surface.has_geometry) {
    WriteNpy(staging / "normal.npy", surface.normal);
    WriteNpy(staging / "p.npy", surface.p);
    WriteNpy(staging / "q.npy", surface.q);
    WriteNpy(staging / "gradient.npy", surface.gradient);
    WriteNpy(staging / "height.npy", surface.height);
    names.insert(names.end(), {"normal.npy", "p.npy", "q.npy", "gradient.npy", "height.npy"});
  }
  const store::GpuMaps maps = store::EncodeGpuMaps(surface);
  if (!cv::imwrite((staging / "albedo.png").string(), store::RgbaToBgra(maps.albedo_rgba)) ||
      !cv::imwrite((staging / "normalmap.png").string(), store::RgbaToBgra(maps.normalmap_rgba)))
    throw std::runtime_error("cannot write PNG maps in " + staging.string());
  // How to read the 8-bit maps back into physical units.
  std::ofstream(staging / "maps.json")
      << nlohmann::json{{"id", surface.id},
                        {"width", surface.width()},
                        {"height", surface.height_px()},
                        {"has_geometry", surface.has_geometry},
                        {"albedo_scale", maps.albedo_scale},
                        {"height_scale_px", maps.height_scale},
                        {"height_offset_px", maps.height_offset}}
             .dump(2)
      << "\n";
  names.push_back("maps.json");
  for (const std::string& name : names) fs::rename(staging / name, dir / name);
  fs::remove_all(staging);
}

}  // namespace textile::io
