#include "indexer/io/diligent_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/core/parse_number.h"
#include "indexer/core/sample_error.h"

namespace textile::io {
namespace fs = std::filesystem;
namespace {

std::string LineError(const fs::path& path, int line_number, const std::string& what) {
  return path.filename().string() + " line " + std::to_string(line_number) + ": " + what;
}

std::string Triple(const cv::Vec3d& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%.9g %.9g %.9g\n", v[0], v[1], v[2]);
  return buffer;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) throw std::runtime_error("cannot write " + path.string());
}

// The image names: filenames.txt, or without it every image in the directory but mask* and *_gt*
// (ground truth), in name order.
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
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && IsImageFile(entry.path()) && name.rfind("mask", 0) != 0 &&
        name.find("_gt") == std::string::npos)
      names.push_back(name);
  }
  if (ec) throw SampleError(id, "cannot list " + dir.string() + ": " + ec.message());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

std::vector<fs::path> SampleInputFiles(const fs::path& dir, const std::string& id) {
  std::vector<fs::path> files;
  for (const char* name : {"filenames.txt", "light_directions.txt", "light_intensities.txt", "mask.png"})
    if (fs::is_regular_file(dir / name)) files.push_back(dir / name);
  // A listed image that is missing is left to the reader, which names it in its error.
  for (const std::string& name : ReadFilenames(dir, id))
    if (fs::is_regular_file(dir / name)) files.push_back(dir / name);
  return files;
}

std::vector<cv::Vec3d> ReadLightTriples(const fs::path& path, const std::string& id) {
  std::ifstream in(path);
  if (!in) throw SampleError(id, "cannot open " + path.filename().string());
  std::vector<cv::Vec3d> rows;
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    std::istringstream fields(line);
    std::vector<std::string> words;
    for (std::string word; fields >> word;) words.push_back(word);
    if (words.empty()) continue;
    if (words.size() != 3)
      throw SampleError(id, LineError(path, line_number, "expected three numbers, got " +
                                                             std::to_string(words.size()) + ": '" +
                                                             line + "'"));
    cv::Vec3d v;
    for (int k = 0; k < 3; ++k) {
      const std::optional<double> number = ParseFiniteDouble(words[k]);
      if (!number)
        throw SampleError(id, LineError(path, line_number, "'" + words[k] +
                                                               "' is not a finite number in '" +
                                                               line + "'"));
      v[k] = *number;
    }
    rows.push_back(v);
  }
  return rows;
}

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
  sample.light_directions = ReadLightTriples(path / "light_directions.txt", id);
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
    sample.light_intensities = ReadLightTriples(path / "light_intensities.txt", id);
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

cv::Mat QuantiseToPng16(const cv::Mat& rgb) {
  CV_Assert(rgb.type() == CV_32FC3);
  cv::Mat bgr, out;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bgr.convertTo(out, CV_16UC3, 65535.0);  // saturate_cast rounds to nearest and clips
  return out;
}

void WritePhotometricSample(const fs::path& dir, const PhotometricSample& sample) {
  const size_t n = sample.images.size();
  if (n == 0 || sample.filenames.size() != n || sample.light_directions.size() != n ||
      (!sample.light_intensities.empty() && sample.light_intensities.size() != n))
    throw std::invalid_argument("WritePhotometricSample: sample '" + sample.id +
                                "' needs one file name and light per image");
  fs::create_directories(dir);
  std::string names, directions, intensities;
  for (size_t i = 0; i < n; ++i) {
    WriteImage(dir / sample.filenames[i], QuantiseToPng16(sample.images[i]));
    names += sample.filenames[i] + "\n";
    directions += Triple(sample.light_directions[i]);
    intensities += Triple(sample.light_intensities.empty() ? cv::Vec3d(1, 1, 1)
                                                           : sample.light_intensities[i]);
  }
  WriteText(dir / "filenames.txt", names);
  WriteText(dir / "light_directions.txt", directions);
  WriteText(dir / "light_intensities.txt", intensities);
  if (!sample.mask.empty()) WriteImage(dir / "mask.png", sample.mask);
}

}  // namespace textile::io
