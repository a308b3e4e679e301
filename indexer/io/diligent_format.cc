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
#include "indexer/io/image_header.h"
#include "indexer/io/png_fast_decode.h"

namespace textile::io {
namespace fs = std::filesystem;
namespace {

// Buffers ReadSampleFiles(path, id, out) keeps for the next sample up to this size each.
constexpr size_t kKeepReadBufferBytes = size_t{64} << 20;

std::string LineError(const std::string& name, int line_number, const std::string& what) {
  return name + " line " + std::to_string(line_number) + ": " + what;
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

// The whole file in one read into `bytes` (its capacity reused; only bytes past its old size are
// zeroed first); false when it cannot be opened or read.
bool ReadWholeFileInto(const fs::path& path, std::string* bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const auto size = static_cast<size_t>(in.tellg());
  bytes->resize(size);
  in.seekg(0);
  return static_cast<bool>(in.read(bytes->data(), static_cast<std::streamsize>(size)));
}

std::optional<std::string> ReadWholeFile(const fs::path& path) {
  std::string bytes;
  if (!ReadWholeFileInto(path, &bytes)) return std::nullopt;
  return bytes;
}

// Reads `path` as the next of `out`'s files, into the buffer of the file in that place before.
void ReadInput(const fs::path& path, const std::string& id, SampleFiles* out,
               std::vector<SampleFile>* before) {
  const size_t place = out->files.size();
  SampleFile file{path.filename().string(), {}};
  if (place < before->size() && (*before)[place].bytes.capacity() <= kKeepReadBufferBytes)
    file.bytes = std::move((*before)[place].bytes);
  if (!ReadWholeFileInto(path, &file.bytes))
    throw SampleError(id, "cannot read " + path.filename().string());
  out->files.push_back(std::move(file));
}

// filenames.txt: one image name per line, surrounding blanks trimmed, blank lines skipped.
std::vector<std::string> ParseFilenames(std::string_view text) {
  std::vector<std::string> names;
  std::istringstream in{std::string(text)};
  std::string line;
  while (std::getline(in, line)) {
    line.erase(line.find_last_not_of(" \t\r") + 1);
    line.erase(0, line.find_first_not_of(" \t"));
    if (!line.empty()) names.push_back(line);
  }
  return names;
}

// Without filenames.txt: every image in the directory but mask* and *_gt* (ground truth), in
// name order.
std::vector<std::string> ListImages(const fs::path& dir, const std::string& id) {
  std::vector<std::string> names;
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

// Bytes whose header CheckImageHeader passed: their signature is PNG, TIFF or JPEG, so
// imdecode's codec search stops at that codec and no other decoder sees them.
cv::Mat DecodeBytes(std::string_view bytes, int flags) {
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                       const_cast<char*>(bytes.data()));  // imdecode only reads it
  return cv::imdecode(buffer, flags);
}

cv::Mat DecodeCheckedOpenCv(std::string_view bytes, const ImageHeader& header,
                            const std::string& name, const std::string& id) {
  if (header.format == ImageFormat::kPng) CheckPngDataLength(bytes, header, name, id);
  const cv::Mat raw = DecodeBytes(bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.empty()) throw SampleError(id, "corrupt or unreadable image " + name);
  double scale = 1.0;
  switch (raw.depth()) {
    case CV_8U: scale = 1.0 / 255.0; break;
    case CV_16U: scale = 1.0 / 65535.0; break;
    case CV_32F: scale = 1.0; break;
    default:
      throw SampleError(id, "unsupported pixel depth in " + name);
  }
  cv::Mat rgb;
  switch (raw.channels()) {
    case 1: cv::cvtColor(raw, rgb, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(raw, rgb, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(raw, rgb, cv::COLOR_BGRA2RGB); break;
    default:
      throw SampleError(id, "unsupported channel count in " + name);
  }
  cv::Mat out;
  rgb.convertTo(out, CV_32FC3, scale);
  // Integer pixels are finite by construction; only float images (TIFF) need the check.
  if (raw.depth() == CV_32F && cv::checkRange(out) == false)
    throw SampleError(id, "non-finite pixels in " + name);
  return out;
}

// The images' headers, each checked against the limits, all of one size, their decoded bytes
// (and the mask's) within the sample's budget: refused before any image is decoded.
void CheckSampleHeaders(const SampleFiles& files, const std::vector<std::string>& names,
                        const std::string& id) {
  DecodeBudget budget;
  ImageHeader first;
  for (size_t i = 0; i < names.size(); ++i) {
    const SampleFile* file = files.Find(names[i]);
    if (!file) throw SampleError(id, "missing image " + names[i]);
    const ImageHeader h = CheckImageHeader(file->bytes, file->name, id);
    if (i == 0) first = h;
    if (h.width != first.width || h.height != first.height)
      throw SampleError(id, "image size mismatch: " + names[i] + " declares " +
                                std::to_string(h.width) + "x" + std::to_string(h.height) + ", " +
                                names[0] + " " + std::to_string(first.width) + "x" +
                                std::to_string(first.height));
    budget.Charge(h.decoded_bytes(), file->name, id);
  }
  if (const SampleFile* mask = files.Find("mask.png")) {
    const ImageHeader h = CheckImageHeader(mask->bytes, mask->name, id);
    if (h.width != first.width || h.height != first.height)
      throw SampleError(id, "mask.png size differs from the images");
    budget.Charge(h.pixels(), mask->name, id);  // CV_8UC1
  }
}

}  // namespace

const SampleFile* SampleFiles::Find(std::string_view name) const {
  for (const auto& file : files)
    if (file.name == name) return &file;
  return nullptr;
}

uint64_t SampleFiles::bytes() const {
  uint64_t total = 0;
  for (const auto& file : files) total += file.bytes.size();
  return total;
}

SampleFiles ReadSampleFiles(const fs::path& path, const std::string& id) {
  SampleFiles out;
  ReadSampleFiles(path, id, &out);
  return out;
}

void ReadSampleFiles(const fs::path& path, const std::string& id, SampleFiles* out) {
  std::vector<SampleFile> before = std::move(out->files);
  out->files.clear();
  out->image_names.clear();
  out->single_image = false;
  out->path = path;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw SampleError(id, "missing sample path " + path.string());
  if (fs::is_regular_file(status)) {
    out->single_image = true;
    ReadInput(path, id, out, &before);
    out->image_names = {out->files[0].name};
    return;
  }
  if (!fs::is_directory(status))
    throw SampleError(id, "neither a file nor a directory: " + path.string());
  for (const char* name : {"filenames.txt", "light_directions.txt", "light_intensities.txt", "mask.png"})
    if (fs::is_regular_file(path / name)) ReadInput(path / name, id, out, &before);
  const SampleFile* list = out->Find("filenames.txt");
  out->image_names = list ? ParseFilenames(list->bytes) : ListImages(path, id);
  // A listed image that is missing is left to the decoder, which names it in its error.
  for (const std::string& name : out->image_names)
    if (fs::is_regular_file(path / name)) ReadInput(path / name, id, out, &before);
}

std::vector<cv::Vec3d> ParseLightTriples(std::string_view text, const std::string& name,
                                         const std::string& id) {
  std::vector<cv::Vec3d> rows;
  std::istringstream in{std::string(text)};
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    std::istringstream fields(line);
    std::vector<std::string> words;
    for (std::string word; fields >> word;) words.push_back(word);
    if (words.empty()) continue;
    if (words.size() != 3)
      throw SampleError(id, LineError(name, line_number, "expected three numbers, got " +
                                                             std::to_string(words.size()) + ": '" +
                                                             line + "'"));
    cv::Vec3d v;
    for (int k = 0; k < 3; ++k) {
      const std::optional<double> number = ParseFiniteDouble(words[k]);
      if (!number)
        throw SampleError(id, LineError(name, line_number, "'" + words[k] +
                                                               "' is not a finite number in '" +
                                                               line + "'"));
      v[k] = *number;
    }
    rows.push_back(v);
  }
  return rows;
}

std::vector<cv::Vec3d> ReadLightTriples(const fs::path& path, const std::string& id) {
  const auto text = ReadWholeFile(path);
  if (!text) throw SampleError(id, "cannot open " + path.filename().string());
  return ParseLightTriples(*text, path.filename().string(), id);
}

bool IsImageFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".jpg" || ext == ".jpeg";
}

cv::Mat DecodeLinearImage(std::string_view bytes, const std::string& name, const std::string& id) {
  const ImageHeader header = CheckImageHeader(bytes, name, id);
  if (header.format == ImageFormat::kPng)
    if (std::optional<cv::Mat> fast = DecodePngLinearRgb(bytes)) return std::move(*fast);
  return DecodeCheckedOpenCv(bytes, header, name, id);
}

cv::Mat DecodeLinearImageOpenCv(std::string_view bytes, const std::string& name,
                                const std::string& id) {
  return DecodeCheckedOpenCv(bytes, CheckImageHeader(bytes, name, id), name, id);
}

cv::Mat DecodeMask(std::string_view bytes, const std::string& name, const std::string& id) {
  const ImageHeader header = CheckImageHeader(bytes, name, id);
  std::optional<cv::Mat> fast;
  if (header.format == ImageFormat::kPng) fast = DecodePngGrey8(bytes);
  if (!fast && header.format == ImageFormat::kPng) CheckPngDataLength(bytes, header, name, id);
  const cv::Mat raw = fast ? std::move(*fast) : DecodeBytes(bytes, cv::IMREAD_GRAYSCALE);
  if (raw.empty()) throw SampleError(id, "corrupt or unreadable " + name);
  return raw > 0;  // as DiLiGenT's masks: any non-zero pixel is inside
}

cv::Mat ReadLinearImage(const fs::path& path, const std::string& id) {
  const std::string name = path.filename().string();
  if (!fs::exists(path)) throw SampleError(id, "missing image " + name);
  const auto bytes = ReadWholeFile(path);
  if (!bytes) throw SampleError(id, "cannot read " + name);
  return DecodeLinearImage(*bytes, name, id);
}

PhotometricSample ReadPhotometricSample(const fs::path& path, const std::string& id) {
  return DecodePhotometricSample(ReadSampleFiles(path, id), id);
}

PhotometricSample DecodePhotometricSample(const SampleFiles& files, const std::string& id) {
  PhotometricSample sample;
  sample.id = id;
  sample.source = files.path;
  const fs::path& path = files.path;

  if (files.single_image) {
    if (!IsImageFile(path)) throw SampleError(id, "not an image file: " + path.string());
    sample.albedo_only = true;
    sample.filenames = {files.files.at(0).name};
    DecodeBudget().Charge(
        CheckImageHeader(files.files[0].bytes, files.files[0].name, id).decoded_bytes(),
        files.files[0].name, id);
    sample.images.push_back(DecodeLinearImage(files.files[0].bytes, files.files[0].name, id));
    sample.mask = cv::Mat(sample.height(), sample.width(), CV_8UC1, cv::Scalar(255));
    return sample;
  }

  sample.filenames = files.image_names;
  if (sample.filenames.empty()) throw SampleError(id, "no images listed or found");
  const SampleFile* directions = files.Find("light_directions.txt");
  if (!directions) throw SampleError(id, "missing light_directions.txt");
  sample.light_directions = ParseLightTriples(directions->bytes, directions->name, id);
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

  if (const SampleFile* intensities = files.Find("light_intensities.txt")) {
    sample.light_intensities = ParseLightTriples(intensities->bytes, intensities->name, id);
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

  CheckSampleHeaders(files, sample.filenames, id);
  const int n = static_cast<int>(sample.filenames.size());
  sample.images.resize(n);
  std::vector<std::string> errors(n);  // reported below in image order, from this thread
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const SampleFile* file = files.Find(sample.filenames[i]);
      try {
        if (!file) throw SampleError(id, "missing image " + sample.filenames[i]);
        sample.images[i] = DecodeLinearImage(file->bytes, file->name, id);
      } catch (const SampleError& e) {
        errors[i] = e.cause();
      }
    }
  });
  for (int i = 0; i < n; ++i) {
    if (!errors[i].empty()) throw SampleError(id, errors[i]);
    if (sample.images[i].size() != sample.images[0].size())
      throw SampleError(id, "image size mismatch: " + sample.filenames[i] + " is " +
                                std::to_string(sample.images[i].cols) + "x" +
                                std::to_string(sample.images[i].rows) + ", " + sample.filenames[0] +
                                " is " + std::to_string(sample.images[0].cols) + "x" +
                                std::to_string(sample.images[0].rows));
  }

  if (const SampleFile* mask_file = files.Find("mask.png")) {
    sample.mask = DecodeMask(mask_file->bytes, mask_file->name, id);
    if (sample.mask.size() != sample.images[0].size())
      throw SampleError(id, "mask.png size differs from the images");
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
