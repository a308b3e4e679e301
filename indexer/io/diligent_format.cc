#include "indexer/io/diligent_format.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/core/sample_error.h"

namespace textile::io {
namespace fs = std::filesystem;
namespace {

// Reads rows of three numbers; a line that is not three finite numbers is an error.
std::vector<cv::Vec3d> ReadTriples(const fs::path& path, const std::string& id) {
  std::ifstream in(path);
  if (!in) throw SampleError(id, "cannot open " + path.filename().string());
  std::vector<cv::Vec3d> rows;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::string a, b, c, extra;
    fields >> a >> b >> c;
    cv::Vec3d v;
    try {
      size_t used = 0;
      v[0] = std::stod(a, &used);
      v[1] = std::stod(b, &used);
      v[2] = std::stod(c, &used);
    } catch (const std::exception&) {
      throw SampleError(id, path.filename().string() + " line " + std::to_string(line_number) +
                                ": expected three numbers, got '" + line + "'");
    }
    if (fields >> extra)
      throw SampleError(id, path.filename().string() + " line " + std::to_string(line_number) +
                                ": more than three numbers");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(v[k]))
        throw SampleError(id, path.filename().string() + " line " + std::to_string(line_number) +
                                  ": non-finite value");
    rows.push_back(v);
  }
  return rows;
}

std::vector<std::string> ReadFilenames(const fs::path& dir, const std::string& id) {
  std::vector<std::string> names;
  const fs::path list = dir / "filenames.txt";
  if (fs::exists(list)) {
    std::ifstream in(list);
    std::string line;
    while (std::getline(in, line)) {
      line.erase(line.find_last_not_of(" \t\r") + 1);
      line.erase(0, line.find_first_not_of(" \t"));
      if (!line.empty()) names.push_back(line);
    }
    return names;
  }
  // No list: every image in the directory except the mask, in name order.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && IsImageFile(entry.path()) && name.rfind("mask", 0) != 0 &&
        name.find("_gt") == std::string::npos)
      names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

bool IsImageFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".jpg" || ext == ".jpeg" ||
         ext == ".bmp" || ext == ".pgm" || ext == ".ppm";
}

cv::Mat ReadLinearImage(const fs::path& path, const std::string& id) {
  if (!fs::exists(path)) throw SampleError(id, "missing image " + path.filename().string());
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.empty())
    throw SampleError(id, "corrupt or unreadable image " + path.filename().string());
  double scale = 1.0;
  switch (raw.depth()) {
    case CV_8U: scale = 1.0 / 255.0; break;
    case CV_16U: scale = 1.0 / 65535.0; break;
    case CV_32F: scale = 1.0; break;
    default:
      throw SampleError(id, "unsupported pixel depth in " + path.filename().string());
  }
  cv::Mat rgb;
  switch (raw.channels()) {
    case 1: cv::cvtColor(raw, rgb, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(raw, rgb, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(raw, rgb, cv::COLOR_BGRA2RGB); break;
    default:
      throw SampleError(id, "unsupported channel count in " + path.filename().string());
  }
  cv::Mat out;
  rgb.convertTo(out, CV_32FC3, scale);
  if (cv::checkRange(out) == false)
    throw SampleError(id, "non-finite pixels in " + path.filename().string());
  return out;
}

PhotometricSample ReadPhotometricSample(const fs::path& path, const std::string& id) {
  PhotometricSample sample;
  sample.id = id;
  sample.source = path;
  if (!fs::exists(path)) throw SampleError(id, "path does not exist: " + path.string());

  if (fs::is_regular_file(path)) {
    if (!IsImageFile(path)) throw SampleError(id, "not an image file: " + path.string());
    sample.albedo_only = true;
    sample.filenames = {path.filename().string()};
    sample.images.push_back(ReadLinearImage(path, id));
    sample.mask = cv::Mat(sample.height(), sample.width(), CV_8UC1, cv::Scalar(255));
    return sample;
  }
  if (!fs::is_directory(path)) throw SampleError(id, "neither a file nor a directory: " + path.string());

  sample.filenames = ReadFilenames(path, id);
  if (sample.filenames.empty()) throw SampleError(id, "no images listed or found");
  if (!fs::exists(path / "light_directions.txt"))
    throw SampleError(id, "missing light_directions.txt");
  sample.light_directions = ReadTriples(path / "light_directions.txt", id);
  if (sample.light_directions.size() != sample.filenames.size())
    throw SampleError(id, "light count mismatch: " + std::to_string(sample.light_directions.size()) +
                              " light directions for " + std::to_string(sample.filenames.size()) +
                              " images");
  for (size_t i = 0; i < sample.light_directions.size(); ++i) {
    const double norm = cv::norm(sample.light_directions[i]);
    if (!(norm > 1e-9))
      throw SampleError(id, "light " + std::to_string(i + 1) + " has a zero direction vector");
    sample.light_directions[i] /= norm;
  }

  if (fs::exists(path / "light_intensities.txt")) {
    sample.light_intensities = ReadTriples(path / "light_intensities.txt", id);
    if (sample.light_intensities.size() != sample.filenames.size())
      throw SampleError(id, "light count mismatch: " +
                                std::to_string(sample.light_intensities.size()) +
                                " light intensities for " + std::to_string(sample.filenames.size()) +
                                " images");
    for (size_t i = 0; i < sample.light_intensities.size(); ++i)
      for (int c = 0; c < 3; ++c)
        if (!(sample.light_intensities[i][c] > 0))
          throw SampleError(id, "light " + std::to_string(i + 1) + " has a non-positive intensity");
  } else {
    sample.light_intensities.assign(sample.filenames.size(), cv::Vec3d(1, 1, 1));
  }

  sample.images.resize(sample.filenames.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(sample.filenames.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      try {
        sample.images[i] = ReadLinearImage(path / sample.filenames[i], id);
      } catch (const SampleError&) {
        sample.images[i].release();  // reported below, in order, from this thread
      }
    }
  });
  for (size_t i = 0; i < sample.images.size(); ++i) {
    if (sample.images[i].empty()) ReadLinearImage(path / sample.filenames[i], id);  // rethrows
    if (sample.images[i].size() != sample.images[0].size())
      throw SampleError(id, "image size mismatch: " + sample.filenames[i] + " is " +
                                std::to_string(sample.images[i].cols) + "x" +
                                std::to_string(sample.images[i].rows) + ", " + sample.filenames[0] +
                                " is " + std::to_string(sample.images[0].cols) + "x" +
                                std::to_string(sample.images[0].rows));
  }

  const fs::path mask_path = path / "mask.png";
  if (fs::exists(mask_path)) {
    const cv::Mat raw = cv::imread(mask_path.string(), cv::IMREAD_GRAYSCALE);
    if (raw.empty()) throw SampleError(id, "corrupt or unreadable mask.png");
    if (raw.size() != sample.images[0].size())
      throw SampleError(id, "mask.png size differs from the images");
    sample.mask = raw > 0;
    if (cv::countNonZero(sample.mask) == 0) throw SampleError(id, "mask.png is empty");
  } else {
    sample.mask = cv::Mat(sample.height(), sample.width(), CV_8UC1, cv::Scalar(255));
  }
  return sample;
}

void WritePhotometricSample(const std::filesystem::path& dir, const PhotometricSample& sample) {
  std::filesystem::create_directories(dir);
  std::ofstream names(dir / "filenames.txt"), lights(dir / "light_directions.txt"),
      intensities(dir / "light_intensities.txt");
  lights.precision(9);
  intensities.precision(9);
  for (size_t i = 0; i < sample.images.size(); ++i) {
    cv::Mat bgr, u16;
    cv::cvtColor(sample.images[i], bgr, cv::COLOR_RGB2BGR);
    bgr.convertTo(u16, CV_16UC3, 65535.0);
    if (!cv::imwrite((dir / sample.filenames[i]).string(), u16))
      throw std::runtime_error("cannot write " + (dir / sample.filenames[i]).string());
    names << sample.filenames[i] << "\n";
    const cv::Vec3d& l = sample.light_directions[i];
    lights << l[0] << " " << l[1] << " " << l[2] << "\n";
    const cv::Vec3d e = i < sample.light_intensities.size() ? sample.light_intensities[i] : cv::Vec3d(1, 1, 1);
    intensities << e[0] << " " << e[1] << " " << e[2] << "\n";
  }
  if (!sample.mask.empty() && cv::countNonZero(sample.mask) != static_cast<int>(sample.mask.total()))
    cv::imwrite((dir / "mask.png").string(), sample.mask);
}

}  // namespace textile::io
