#include "indexer/io/surface_io.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "indexer/io/npy.h"
#include "indexer/store/gpu_maps.h"

namespace textile::io {
namespace fs = std::filesystem;
namespace {

void Require(const Surface& surface, const cv::Mat& map, int type, const char* name) {
  if (map.empty() || map.type() != type || map.size() != surface.albedo.size())
    throw std::invalid_argument("surface '" + surface.id + "': " + name +
                                (map.empty() ? " is missing" : " has the wrong type or size"));
}

void WriteFiles(const Surface& surface, const fs::path& dir) {
  WriteNpy(dir / "albedo.npy", surface.albedo);
  if (surface.has_geometry) {
    WriteNpy(dir / "normal.npy", surface.normal);
    WriteNpy(dir / "p.npy", surface.p);
    WriteNpy(dir / "q.npy", surface.q);
    WriteNpy(dir / "gradient.npy", surface.gradient);
    WriteNpy(dir / "height.npy", surface.height);
  }
  const store::GpuMaps maps = store::EncodeGpuMaps(surface);
  if (!cv::imwrite((dir / "albedo.png").string(), store::RgbaToBgra(maps.albedo_rgba)) ||
      !cv::imwrite((dir / "normalmap.png").string(), store::RgbaToBgra(maps.normalmap_rgba)) ||
      !cv::imwrite((dir / "mask.png").string(), surface.mask))
    throw std::runtime_error("cannot write PNG maps in " + dir.string());
  // How to read the 8-bit maps back into physical units.
  std::ofstream json(dir / "maps.json");
  json << nlohmann::json{{"id", surface.id},
                         {"width", surface.width()},
                         {"height", surface.height_px()},
                         {"has_geometry", surface.has_geometry},
                         {"albedo_scale", maps.albedo_scale},
                         {"height_scale_px", maps.height_scale},
                         {"height_offset_px", maps.height_offset}}
              .dump(2)
       << "\n";
  if (!json.flush()) throw std::runtime_error("cannot write " + (dir / "maps.json").string());
}

// An existing target may be replaced only if it is a surface directory (or empty).
void CheckReplaceable(const fs::path& dir) {
  if (!fs::is_directory(dir))
    throw std::runtime_error("cannot write surface " + dir.string() + ": it exists and is not a directory");
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    bool known = false;
    for (auto file : kSurfaceFiles) known = known || name == file;
    if (!known || !entry.is_regular_file())
      throw std::runtime_error("refusing to replace " + dir.string() + ": it holds '" + name +
                               "', which is not a surface file");
  }
}

fs::path MakeSibling(const fs::path& dir, const std::string& tag) {
  std::string name = ".";
  name.append(dir.filename().string()).append(tag).append("-XXXXXX");
  std::string pattern = (dir.parent_path() / name).string();
  if (!mkdtemp(pattern.data()))
    throw std::system_error(errno, std::generic_category(), "cannot create " + pattern);
  return pattern;
}

// Makes `staging` the directory `dir` with one rename.
void Publish(const fs::path& staging, const fs::path& dir) {
  if (std::rename(staging.c_str(), dir.c_str()) == 0) return;  // dir absent (or an empty dir)
  const int rename_errno = errno;
  if (rename_errno != ENOTEMPTY && rename_errno != EEXIST)
    throw std::system_error(rename_errno, std::generic_category(),
                            "cannot rename " + staging.string() + " to " + dir.string());
  // Swap the new directory in atomically; staging then holds the old one.
  if (renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(staging);
    return;
  }
  if (errno != EINVAL && errno != ENOSYS)
    throw std::system_error(errno, std::generic_category(),
                            "cannot exchange " + staging.string() + " and " + dir.string());
  // A filesystem without RENAME_EXCHANGE: move the old one aside first.
  const fs::path old = MakeSibling(dir, ".old");
  fs::rename(dir, old / "surface");
  fs::rename(staging, dir);
  fs::remove_all(old);
}

cv::Mat ReadArray(const fs::path& path, const std::string& id, int channels, const cv::Size& size) {
  cv::Mat m;
  try {
    m = ReadNpy(path);
  } catch (const std::exception& e) {
    throw SampleError(id, e.what());
  }
  if (m.channels() != channels)
    throw SampleError(id, path.filename().string() + " has " + std::to_string(m.channels()) +
                              " channels, expected " + std::to_string(channels));
  if (!size.empty() && m.size() != size)
    throw SampleError(id, path.filename().string() + " is " + std::to_string(m.cols) + " x " +
                              std::to_string(m.rows) + ", albedo.npy " + std::to_string(size.width) +
                              " x " + std::to_string(size.height));
  return m;
}

}  // namespace

void WriteSurface(const Surface& surface, const fs::path& dir) {
  Require(surface, surface.albedo, CV_32FC3, "albedo");
  Require(surface, surface.mask, CV_8UC1, "mask");
  if (surface.has_geometry) {
    Require(surface, surface.normal, CV_32FC3, "normal");
    Require(surface, surface.p, CV_32FC1, "p");
    Require(surface, surface.q, CV_32FC1, "q");
    Require(surface, surface.gradient, CV_32FC1, "gradient");
    Require(surface, surface.height, CV_32FC1, "height");
  }
  fs::path target = fs::absolute(dir).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();  // "out/"
  fs::create_directories(target.parent_path());
  if (fs::exists(fs::symlink_status(target))) CheckReplaceable(target);
  const fs::path staging = MakeSibling(target, ".partial");
  try {
    WriteFiles(surface, staging);
    Publish(staging, target);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
}

Surface ReadSurface(const fs::path& dir, const std::string& id) {
  Surface s;
  s.id = id;
  if (!fs::exists(dir / "albedo.npy")) throw SampleError(id, "no albedo.npy in " + dir.string());
  s.albedo = ReadArray(dir / "albedo.npy", id, 3, {});
  const cv::Size size = s.albedo.size();
  if (fs::exists(dir / "mask.png")) {
    std::ifstream in(dir / "mask.png", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    if (!in && !in.eof()) throw SampleError(id, "cannot read mask.png");
    s.mask = DecodeMask(bytes, "mask.png", id);  // as the DiLiGenT reader
    if (s.mask.size() != size) throw SampleError(id, "mask.png size differs from albedo.npy");
  } else {
    s.mask = cv::Mat(size, CV_8UC1, cv::Scalar(255));
  }
  if (!fs::exists(dir / "normal.npy")) return s;
  s.has_geometry = true;
  s.normal = ReadArray(dir / "normal.npy", id, 3, size);
  cv::Mat p, q, g;  // the derivation for whichever of the three files is absent
  if (!fs::exists(dir / "p.npy") || !fs::exists(dir / "q.npy") || !fs::exists(dir / "gradient.npy"))
    NormalsToGradients(s.normal, s.mask, &p, &q, &g);
  const auto read_or = [&](const char* name, const cv::Mat& derived) {
    return fs::exists(dir / name) ? ReadArray(dir / name, id, 1, size) : derived;
  };
  s.p = read_or("p.npy", p);
  s.q = read_or("q.npy", q);
  s.gradient = read_or("gradient.npy", g);
  if (fs::exists(dir / "height.npy")) s.height = ReadArray(dir / "height.npy", id, 1, size);
  return s;
}

}  // namespace textile::io
