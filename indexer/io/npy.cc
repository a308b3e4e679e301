#include "indexer/io/npy.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "indexer/core/parse_number.h"
#include "indexer/io/image_header.h"

namespace textile::io {
namespace {

std::runtime_error NpyError(const std::filesystem::path& path, const std::string& cause) {
  return std::runtime_error("npy '" + path.string() + "': " + cause);
}

}  // namespace

void WriteNpy(const std::filesystem::path& path, const cv::Mat& mat) {
  CV_Assert(mat.depth() == CV_32F && mat.dims == 2);
  std::ostringstream shape;
  shape << "(" << mat.rows << ", " << mat.cols;
  if (mat.channels() > 1) shape << ", " << mat.channels();
  shape << ")";
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape.str() + ", }";
  // Magic (6) + version (2) + length (2) + header + '\n' padded to a multiple of 64.
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');

  const std::filesystem::path tmp = path.string() + ".part";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw NpyError(path, "cannot open for writing");
    const char magic[8] = {'\x93', 'N', 'U', 'M', 'P', 'Y', 1, 0};
    out.write(magic, 8);
    const uint16_t len = static_cast<uint16_t>(header.size());
    out.put(static_cast<char>(len & 0xff));
    out.put(static_cast<char>(len >> 8));
    out.write(header.data(), header.size());
    const cv::Mat contiguous = mat.isContinuous() ? mat : mat.clone();
    out.write(reinterpret_cast<const char*>(contiguous.data), contiguous.total() * contiguous.elemSize());
    if (!out) throw NpyError(path, "write failed");
  }
  // Rename so that a reader never sees a half-written file.
  std::filesystem::rename(tmp, path);
}

cv::Mat ReadNpy(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw NpyError(path, "cannot open");
  char magic[8];
  if (!in.read(magic, 8) || std::string(magic, 6) != "\x93NUMPY") throw NpyError(path, "not a .npy file");
  uint32_t header_len = 0;
  if (magic[6] == 1) {
    unsigned char b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    header_len = b[0] | (b[1] << 8);
  } else {
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
  }
  // The length is the file's word: check it against the file before allocating (fuzzing found
  // a 1.3 GB header length in a 20-byte file).
  std::error_code size_error;
  const uintmax_t file_size = std::filesystem::file_size(path, size_error);
  if (size_error || header_len > file_size) throw NpyError(path, "truncated header");
  std::string header(header_len, '\0');
  if (!in.read(header.data(), header_len)) throw NpyError(path, "truncated header");

  std::smatch m;
  if (!std::regex_search(header, m, std::regex("'descr':\\s*'([<|=]f[48])'")))
    throw NpyError(path, "only little-endian float32/float64 is supported: " + header);
  const bool f64 = m[1].str().back() == '8';
  const bool fortran = std::regex_search(header, std::regex("'fortran_order':\\s*True"));
  if (!std::regex_search(header, m, std::regex("'shape':\\s*\\(([^)]*)\\)")))
    throw NpyError(path, "no shape");
  std::vector<int> shape;
  std::stringstream dims(m[1].str());
  for (std::string token; std::getline(dims, token, ',');) {
    if (token.find_first_not_of(" ") == std::string::npos) continue;
    const std::optional<int> dim = ParseInt(token);
    if (!dim || *dim < 0) throw NpyError(path, "bad dimension '" + token + "' in shape " + m[0].str());
    shape.push_back(*dim);
  }
  if (shape.size() < 2 || shape.size() > 3 || (shape.size() == 3 && (shape[2] < 1 || shape[2] > 4)))
    throw NpyError(path, "shape must be H x W or H x W x C with C <= 4");
  const int channels = shape.size() == 3 ? shape[2] : 1;
  // The limit every image reader applies (image_header.h), before the data is read.
  const uint64_t pixels = uint64_t(shape[0]) * uint64_t(shape[1]);
  if (pixels > GetImageLimits().max_pixels)
    throw NpyError(path, "shape " + m[0].str() + " declares " + std::to_string(pixels) +
                             " pixels, over the limit of " +
                             std::to_string(GetImageLimits().max_pixels) + " (--max-image-pixels)");
  const size_t count = static_cast<size_t>(shape[0]) * shape[1] * channels;
  // Refuse a shape the file cannot hold before allocating for it.
  const auto data_start = static_cast<uintmax_t>(in.tellg());
  const uintmax_t size = std::filesystem::file_size(path);
  if (size < data_start || (size - data_start) / (f64 ? 8 : 4) < count)
    throw NpyError(path, "truncated data (shape " + m[0].str() + ")");

  std::vector<float> values(count);
  if (f64) {
    std::vector<double> buffer(count);
    if (!in.read(reinterpret_cast<char*>(buffer.data()), count * 8)) throw NpyError(path, "truncated data");
    for (size_t i = 0; i < count; ++i) values[i] = static_cast<float>(buffer[i]);
  } else if (!in.read(reinterpret_cast<char*>(values.data()), count * 4)) {
    throw NpyError(path, "truncated data");
  }
  const int rows = shape[0], cols = shape[1];
  cv::Mat out(rows, cols, CV_32FC(channels));
  float* dst = out.ptr<float>();
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      for (int k = 0; k < channels; ++k) {
        // Fortran order (scipy.io / MATLAB exports): the first index varies fastest.
        const size_t src = fortran ? i + static_cast<size_t>(rows) * (j + static_cast<size_t>(cols) * k)
                                   : (static_cast<size_t>(i) * cols + j) * channels + k;
        dst[(static_cast<size_t>(i) * cols + j) * channels + k] = values[src];
      }
  return out;
}

}  // namespace textile::io
