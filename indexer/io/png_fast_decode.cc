#include "indexer/io/png_fast_decode.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include <libdeflate.h>

#include "indexer/io/image_header.h"
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace textile::io {
namespace {

// PNG (ISO/IEC 15948, W3C PNG 2nd edition) and the limits a libpng 1.6 read and OpenCV 4.6's
// imdecode apply: a file beyond them is left to OpenCV, which refuses it as before.
constexpr unsigned char kSignature[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
constexpr uint32_t kMaxChunkBytes = 8000000;    // libpng PNG_USER_CHUNK_MALLOC_MAX
constexpr uint32_t kMaxSide = 1000000;          // libpng PNG_USER_WIDTH_MAX, _HEIGHT_MAX
constexpr uint64_t kMaxPixels = uint64_t{1} << 30;  // OpenCV CV_IO_MAX_IMAGE_PIXELS
// Scratch kept by a thread between images up to this size (a 2048 x 2048 RGB16 capture).
constexpr size_t kKeepScratchBytes = size_t{32} << 20;
// Exactly the factors OpenCV's convertTo applies (it rounds the double scale to float and
// computes src * scale + 0 in float), so that the pixels are bit for bit the same.
const float kScale8 = static_cast<float>(1.0 / 255.0);
const float kScale16 = static_cast<float>(1.0 / 65535.0);

uint32_t Be32(const unsigned char* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3];
}

constexpr uint32_t Tag(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) << 24 | uint32_t(uint8_t(s[1])) << 16 |
         uint32_t(uint8_t(s[2])) << 8 | uint8_t(s[3]);
}

#if defined(__SSE2__)
__m128i Load8(const unsigned char* p) {
  return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
}
void Store8(unsigned char* p, __m128i v) { _mm_storel_epi64(reinterpret_cast<__m128i*>(p), v); }
#endif

bool IsLetter(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

struct Header {
  uint32_t width = 0, height = 0;
  int channels = 0;          // 1 grey, 3 RGB
  int bytes_per_sample = 0;  // 1 or 2
  size_t row_bytes() const { return size_t{width} * channels * bytes_per_sample; }
};

// IHDR's 13 bytes; false for what the fast path leaves to OpenCV.
bool ParseHeader(const unsigned char* p, Header* h) {
  h->width = Be32(p);
  h->height = Be32(p + 4);
  const int depth = p[8], colour = p[9];
  if (h->width == 0 || h->height == 0 || h->width > kMaxSide || h->height > kMaxSide ||
      uint64_t{h->width} * h->height > std::min(kMaxPixels, GetImageLimits().max_pixels))
    return false;
  if (depth != 8 && depth != 16) return false;
  if (colour != 0 && colour != 2) return false;  // palette and alpha go to OpenCV
  if (p[10] != 0 || p[11] != 0 || p[12] != 0) return false;  // deflate, filter 0, no interlace
  h->channels = colour == 2 ? 3 : 1;
  h->bytes_per_sample = depth / 8;
  return true;
}

// PNG filter types (PNG spec, 9.2-9.4) undone from `src` (a row as stored, after its filter
// byte) into `cur`, given `prev`, the previous row unfiltered (zeros for the first row). Both
// row buffers and `src` may be read and `cur` written up to 16 bytes past the row's end (the
// scratch buffers are padded): Sub and Average move a pixel (bpp <= 6 bytes) per 8-byte SSE2
// load and store, carrying the previous pixel in a register instead of through memory (the
// byte loop's store-to-load dependency was most of the decode after the inflate).
bool Unfilter(int type, const unsigned char* __restrict src, const unsigned char* __restrict prev,
              unsigned char* __restrict cur, size_t n, size_t bpp) {
  switch (type) {
    case 0: std::memcpy(cur, src, n); return true;
    case 1: {
#if defined(__SSE2__)
      __m128i a = _mm_setzero_si128();
      for (size_t i = 0; i < n; i += bpp) {
        a = _mm_add_epi8(a, Load8(src + i));
        Store8(cur + i, a);
      }
#else
      for (size_t i = 0; i < n; ++i) cur[i] = uint8_t(src[i] + (i >= bpp ? cur[i - bpp] : 0));
#endif
      return true;
    }
    case 2:
      for (size_t i = 0; i < n; ++i) cur[i] = uint8_t(src[i] + prev[i]);
      return true;
    case 3: {
#if defined(__SSE2__)
      // floor((a + b) / 2) per byte = (a & b) + ((a ^ b) >> 1), without 9-bit sums.
      const __m128i low7 = _mm_set1_epi8(0x7f);
      __m128i a = _mm_setzero_si128();
      for (size_t i = 0; i < n; i += bpp) {
        const __m128i b = Load8(prev + i);
        const __m128i mean = _mm_add_epi8(
            _mm_and_si128(a, b), _mm_and_si128(_mm_srli_epi16(_mm_xor_si128(a, b), 1), low7));
        a = _mm_add_epi8(Load8(src + i), mean);
        Store8(cur + i, a);
      }
#else
      for (size_t i = 0; i < n; ++i)
        cur[i] = uint8_t(src[i] + ((unsigned{i >= bpp ? cur[i - bpp] : uint8_t{0}} + prev[i]) >> 1));
#endif
      return true;
    }
    case 4:
      for (size_t i = 0; i < bpp; ++i) cur[i] = uint8_t(src[i] + prev[i]);
      for (size_t i = bpp; i < n; ++i) {
        const int a = cur[i - bpp], b = prev[i], c = prev[i - bpp];
        const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
        cur[i] = uint8_t(src[i] + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c));
      }
      return true;
    default: return false;  // libpng: "bad adaptive filter value"
  }
}

// An unfiltered row to linear RGB floats: 16-bit samples are big-endian.
void RowToFloat(const unsigned char* row, float* out, uint32_t width, int channels, int bytes) {
  if (channels == 3 && bytes == 2) {
    const size_t n = size_t{width} * 3;
    size_t i = 0;
#if defined(__SSE2__)
    const __m128 scale = _mm_set1_ps(kScale16);
    const __m128i zero = _mm_setzero_si128();
    for (; i + 8 <= n; i += 8) {
      __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + 2 * i));
      v = _mm_or_si128(_mm_slli_epi16(v, 8), _mm_srli_epi16(v, 8));  // to host order
      // Exact: the samples are below 2^24, and mulps rounds as mulss (and convertTo) does.
      _mm_storeu_ps(out + i, _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpacklo_epi16(v, zero)), scale));
      _mm_storeu_ps(out + i + 4, _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpackhi_epi16(v, zero)), scale));
    }
#endif
    for (; i < n; ++i)
      out[i] = static_cast<float>(unsigned{row[2 * i]} << 8 | row[2 * i + 1]) * kScale16;
  } else if (channels == 3) {
    for (size_t i = 0; i < size_t{width} * 3; ++i) out[i] = static_cast<float>(row[i]) * kScale8;
  } else {
    for (uint32_t x = 0; x < width; ++x) {
      const float v = bytes == 2
                          ? static_cast<float>(unsigned{row[2 * x]} << 8 | row[2 * x + 1]) * kScale16
                          : static_cast<float>(row[x]) * kScale8;
      out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = v;
    }
  }
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// Per-thread state: the decompressor and buffers reused from image to image (a fresh buffer
// per image costs its page faults again, which dominated the old path on a VM that faults fresh
// pages slowly).
struct Scratch {
  std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> inflater{
      libdeflate_alloc_decompressor()};
  std::vector<unsigned char> idat, raw, rows[2];
  void Trim() {
    for (auto* v : {&idat, &raw, &rows[0], &rows[1]})
      if (v->capacity() > kKeepScratchBytes) std::vector<unsigned char>().swap(*v);
  }
};

enum class Output { kLinearRgb, kGrey8 };

std::optional<cv::Mat> Decode(const unsigned char* data, size_t size, Output output,
                              Scratch& scratch) {
  if (size < sizeof kSignature || std::memcmp(data, kSignature, sizeof kSignature) != 0)
    return std::nullopt;
  Header header;
  bool have_header = false, idat_done = false, have_end = false;
  const unsigned char* single_idat = nullptr;  // the data when there is one IDAT, not copied
  size_t idat_bytes = 0, idat_chunks = 0;
  scratch.idat.clear();
  for (size_t pos = sizeof kSignature; !have_end;) {
    if (size - pos < 12) return std::nullopt;  // truncated
    const uint32_t length = Be32(data + pos);
    const unsigned char* type = data + pos + 4;
    if (length > size - pos - 12) return std::nullopt;  // truncated
    for (int i = 0; i < 4; ++i)
      if (!IsLetter(type[i])) return std::nullopt;
    const unsigned char* body = type + 4;
    if (libdeflate_crc32(0, type, size_t{length} + 4) != Be32(body + length)) return std::nullopt;
    const uint32_t tag = Be32(type);
    const bool critical = (type[0] & 0x20) == 0;
    if (!have_header) {
      if (tag != Tag("IHDR") || length != 13 || !ParseHeader(body, &header)) return std::nullopt;
      have_header = true;
    } else if (tag == Tag("IDAT")) {
      if (idat_done) return std::nullopt;  // IDATs not consecutive
      const uint64_t raw_bytes = uint64_t{header.height} * (header.row_bytes() + 1);
      if (length > kMaxChunkBytes && length > raw_bytes) return std::nullopt;  // libpng's limit
      if (idat_chunks == 1) scratch.idat.assign(single_idat, single_idat + idat_bytes);
      if (idat_chunks >= 1) scratch.idat.insert(scratch.idat.end(), body, body + length);
      single_idat = body;
      idat_bytes += length;
      ++idat_chunks;
    } else {
      if (idat_chunks > 0) idat_done = true;
      if (tag == Tag("IEND")) {
        if (idat_chunks == 0 || length != 0) return std::nullopt;
        have_end = true;
      } else if (critical || tag == Tag("tRNS") || tag == Tag("eXIf") || length > kMaxChunkBytes) {
        return std::nullopt;  // IHDR again, PLTE, unknown critical chunks, transparency, EXIF
      }
    }
    pos += size_t{length} + 12;
  }

  if (output == Output::kGrey8 && (header.channels != 1 || header.bytes_per_sample != 1))
    return std::nullopt;
  const size_t row_bytes = header.row_bytes(), stride = row_bytes + 1;
  const size_t raw_bytes = size_t{header.height} * stride;
  constexpr size_t kPad = 16;  // Unfilter's and RowToFloat's reads and writes past a row
  scratch.raw.resize(raw_bytes + kPad);
  const unsigned char* in = idat_chunks == 1 ? single_idat : scratch.idat.data();
  size_t consumed = 0;
  // nullptr for the output size: success means exactly raw_bytes came out.
  if (libdeflate_zlib_decompress_ex(scratch.inflater.get(), in, idat_bytes, scratch.raw.data(),
                                    raw_bytes, &consumed, nullptr) != LIBDEFLATE_SUCCESS ||
      consumed != idat_bytes)
    return std::nullopt;

  const size_t bpp = size_t(header.channels) * header.bytes_per_sample;
  unsigned char* prev = (scratch.rows[0].assign(row_bytes + kPad, 0), scratch.rows[0].data());
  unsigned char* cur = (scratch.rows[1].resize(row_bytes + kPad), scratch.rows[1].data());
  const bool grey8 = output == Output::kGrey8;
  cv::Mat out(int(header.height), int(header.width), grey8 ? CV_8UC1 : CV_32FC3);
  for (uint32_t y = 0; y < header.height; ++y) {
    const unsigned char* row = scratch.raw.data() + size_t{y} * stride;
    if (!Unfilter(row[0], row + 1, prev, cur, row_bytes, bpp)) return std::nullopt;
    if (grey8)
      std::memcpy(out.ptr(int(y)), cur, row_bytes);
    else
      RowToFloat(cur, out.ptr<float>(int(y)), header.width, header.channels,
                 header.bytes_per_sample);
    std::swap(prev, cur);
  }
  return out;
}

std::optional<cv::Mat> DecodeWithScratch(std::string_view bytes, Output output) {
  thread_local Scratch scratch;
  if (!scratch.inflater) return std::nullopt;  // out of memory: OpenCV's path decides
  std::optional<cv::Mat> out;
  try {
    out = Decode(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), output,
                 scratch);
  } catch (const std::bad_alloc&) {  // a huge image: OpenCV's path decides, as before
  } catch (const cv::Exception&) {
  }
  scratch.Trim();
  return out;
}

}  // namespace

std::optional<cv::Mat> DecodePngLinearRgb(std::string_view bytes) {
  return DecodeWithScratch(bytes, Output::kLinearRgb);
}

std::optional<cv::Mat> DecodePngGrey8(std::string_view bytes) {
  return DecodeWithScratch(bytes, Output::kGrey8);
}

}  // namespace textile::io
