#include "indexer/io/image_header.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <set>

#include <vector>

#include <zlib.h>

#include "indexer/core/sample_error.h"

namespace textile::io {
namespace {

constexpr unsigned char kPngSignature[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
constexpr int kMaxTiffPages = 256;        // more IFDs than this: refused, not walked
constexpr uint64_t kMaxTiffSamples = 16;  // BitsPerSample values read per IFD
constexpr uint64_t kMaxSide = (uint64_t{1} << 31) - 1;

std::atomic<uint64_t> max_pixels{kDefaultMaxImagePixels};
std::atomic<uint64_t> max_decoded_bytes{kDefaultMaxDecodedBytes};

// Reads integers from the bytes, refusing (SampleError naming the file) past their end.
class Reader {
 public:
  Reader(std::string_view bytes, bool little, const std::string& name, const std::string& id)
      : bytes_(bytes), little_(little), name_(name), id_(id) {}
  uint64_t Get(uint64_t at, int n) const {
    if (at > bytes_.size() || uint64_t(n) > bytes_.size() - at) Fail("is cut short in its header");
    uint64_t v = 0;
    for (int k = 0; k < n; ++k)
      v |= uint64_t(uint8_t(bytes_[at + k])) << (8 * (little_ ? k : n - 1 - k));
    return v;
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw SampleError(id_, "image " + name_ + " " + what);
  }
  size_t size() const { return bytes_.size(); }

 private:
  std::string_view bytes_;
  bool little_;
  const std::string& name_;
  const std::string& id_;
};

// PNG spec 11.2.2: IHDR first, 13 bytes: width, height, bit depth, colour type, compression,
// filter, interlace; the depths each colour type allows (table 11.1).
ImageHeader ParsePng(const Reader& r) {
  if (r.Get(8, 4) != 13 || r.Get(12, 4) != 0x49484452) r.Fail("has no IHDR chunk first");
  ImageHeader h{ImageFormat::kPng, r.Get(16, 4), r.Get(20, 4)};
  const int depth = int(r.Get(24, 1)), colour = int(r.Get(25, 1));
  const bool ok =
      (colour == 0 && (depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16)) ||
      (colour == 3 && (depth == 1 || depth == 2 || depth == 4 || depth == 8)) ||
      ((colour == 2 || colour == 4 || colour == 6) && (depth == 8 || depth == 16));
  if (!ok)
    r.Fail("declares PNG colour type " + std::to_string(colour) + " with " + std::to_string(depth) +
           " bits, which PNG does not define");
  h.channels = colour == 0 ? 1 : colour == 4 ? 2 : colour == 6 ? 4 : 3;
  h.bits_per_sample = depth;
  if (r.Get(26, 1) != 0 || r.Get(27, 1) != 0 || r.Get(28, 1) > 1)
    r.Fail("declares a PNG compression, filter or interlace method PNG does not define");
  return h;
}

// One TIFF field's value when it is one SHORT (3) or LONG (4), held in place (TIFF 6.0,
// section 2: a value of 4 bytes or fewer is left-justified in the entry's last 4 bytes).
uint64_t InlineValue(const Reader& r, uint64_t entry) {
  const uint64_t type = r.Get(entry + 2, 2);
  if (r.Get(entry + 4, 4) != 1) r.Fail("has a TIFF size field of more than one value");
  if (type == 3) return r.Get(entry + 8, 2);
  if (type == 4) return r.Get(entry + 8, 4);
  r.Fail("has a TIFF size field of type " + std::to_string(type) + " (SHORT or LONG expected)");
}

// BitsPerSample (258): `count` SHORTs, in place when they fit in 4 bytes, else at an offset.
// Every sample must have the same depth, as libtiff and OpenCV read them.
int BitsPerSample(const Reader& r, uint64_t entry) {
  const uint64_t count = r.Get(entry + 4, 4);
  if (r.Get(entry + 2, 2) != 3 || count == 0 || count > kMaxTiffSamples)
    r.Fail("has a malformed TIFF BitsPerSample field");
  const uint64_t at = count <= 2 ? entry + 8 : r.Get(entry + 8, 4);
  const uint64_t bits = r.Get(at, 2);
  for (uint64_t i = 1; i < count; ++i)
    if (r.Get(at + 2 * i, 2) != bits) r.Fail("declares TIFF samples of different bit depths");
  return int(bits);
}

// One IFD (TIFF 6.0, section 2): its image's fields, and the next IFD's offset in *next.
ImageHeader ParseTiffPage(const Reader& r, uint64_t ifd, uint64_t* next) {
  const uint64_t entries = r.Get(ifd, 2);
  ImageHeader h{ImageFormat::kTiff};
  h.channels = 1;  // the defaults of SamplesPerPixel and BitsPerSample
  h.bits_per_sample = 1;
  uint64_t tile_width = 0, tile_length = 0;
  std::set<uint64_t> read;
  for (uint64_t e = 0; e < entries; ++e) {
    const uint64_t at = ifd + 2 + 12 * e;
    const uint64_t tag = r.Get(at, 2);
    // libtiff keeps the first of a repeated field ("Duplicate field ignored"): a second one
    // of a size field would make this parse and the decoder disagree.
    if ((tag == 256 || tag == 257 || tag == 258 || tag == 277 || tag == 322 || tag == 323) &&
        !read.insert(tag).second)
      r.Fail("declares TIFF field " + std::to_string(tag) + " twice in one IFD");
    switch (tag) {
      case 256:
        h.width = InlineValue(r, at);
        break;
      case 257:
        h.height = InlineValue(r, at);
        break;
      case 258:
        h.bits_per_sample = BitsPerSample(r, at);
        break;
      case 277:
        h.channels = int(std::min<uint64_t>(InlineValue(r, at), 1 << 16));
        break;
      case 322:
        tile_width = InlineValue(r, at);
        break;
      case 323:
        tile_length = InlineValue(r, at);
        break;
      default:
        break;
    }
  }
  *next = r.Get(ifd + 2 + 12 * entries, 4);
  if (h.width == 0 || h.height == 0) r.Fail("has a TIFF page without ImageWidth or ImageLength");
  // Tiles are multiples of 16 (TIFF 6.0, section 15) and the decoders allocate one whole: one
  // larger than the page it tiles would be an allocation the page's size does not show.
  const auto round16 = [](uint64_t n) { return (n + 15) / 16 * 16; };
  if (tile_width > round16(h.width) || tile_length > round16(h.height))
    r.Fail("declares TIFF tiles of " + std::to_string(tile_width) + " x " +
           std::to_string(tile_length) + " for a page of " + std::to_string(h.width) + " x " +
           std::to_string(h.height));
  return h;
}

ImageHeader ParseTiff(const Reader& r) {
  ImageHeader first;
  std::set<uint64_t> seen;
  for (uint64_t ifd = r.Get(4, 4); ifd != 0;) {
    if (!seen.insert(ifd).second) r.Fail("has a loop of TIFF IFDs");
    if (int(seen.size()) > kMaxTiffPages)
      r.Fail("holds more than " + std::to_string(kMaxTiffPages) + " TIFF pages");
    const ImageHeader page = ParseTiffPage(r, ifd, &ifd);
    if (page.channels < 1 || page.channels > 4)
      r.Fail("declares " + std::to_string(page.channels) + " samples per pixel (1 to 4 are read)");
    const int b = page.bits_per_sample;
    if (b != 1 && b != 2 && b != 4 && b != 8 && b != 16 && b != 32)
      r.Fail("declares " + std::to_string(b) + " bits per sample (1, 2, 4, 8, 16 or 32 are read)");
    if (page.width > kMaxSide || page.height > kMaxSide)
      r.Fail("declares a TIFF page of " + page.Shape() + ", a side over " +
             std::to_string(kMaxSide));
    if (seen.size() == 1) first = page;
    first.largest_page_pixels = std::max(first.largest_page_pixels, page.pixels());
  }
  if (seen.empty()) r.Fail("has no TIFF page");
  first.pages = int(seen.size());
  return first;
}

// ITU T.81, B.1.1: markers FF xx after SOI; each but the standalone ones has a 2-byte length.
// The frame header (SOF0-15 but DHT C4, JPG C8, DAC CC): precision, height, width, components.
ImageHeader ParseJpeg(const Reader& r) {
  uint64_t pos = 2;
  while (true) {
    if (r.Get(pos, 1) != 0xFF) r.Fail("has a JPEG segment that does not start with a marker");
    while (r.Get(pos, 1) == 0xFF) ++pos;  // fill bytes (B.1.1.2)
    const uint64_t marker = r.Get(pos, 1);
    ++pos;
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;
    if (marker == 0xD9 || marker == 0xDA) r.Fail("has no JPEG frame header before its scan");
    const uint64_t length = r.Get(pos, 2);
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      ImageHeader h{ImageFormat::kJpeg, r.Get(pos + 5, 2), r.Get(pos + 3, 2)};
      h.bits_per_sample = int(r.Get(pos + 2, 1));
      h.channels = int(r.Get(pos + 7, 1));
      if (h.height == 0) r.Fail("leaves its JPEG height to a DNL marker (not read)");
      if (h.bits_per_sample != 8 && h.bits_per_sample != 12)
        r.Fail("declares a JPEG precision of " + std::to_string(h.bits_per_sample) + " bits");
      if (h.channels != 1 && h.channels != 3 && h.channels != 4)
        r.Fail("declares " + std::to_string(h.channels) + " JPEG components (1, 3 or 4 are read)");
      return h;
    }
    if (length < 2) r.Fail("has a JPEG segment shorter than its length field");
    pos += length;
  }
}

// The bytes a PNG's rows take once inflated (PNG spec 7.2 and 8.2): a filter byte and the packed
// samples per row, per Adam7 pass (columns from x0 by dx, rows from y0 by dy) when interlaced.
uint64_t PngRawBytes(const ImageHeader& h, bool interlaced) {
  const uint64_t bits = uint64_t(h.channels) * h.bits_per_sample;
  const auto pass = [&](uint64_t x0, uint64_t dx, uint64_t y0, uint64_t dy) -> uint64_t {
    if (h.width <= x0 || h.height <= y0) return 0;
    const uint64_t cols = (h.width - x0 + dx - 1) / dx, rows = (h.height - y0 + dy - 1) / dy;
    return rows * (1 + (cols * bits + 7) / 8);
  };
  if (!interlaced) return pass(0, 1, 0, 1);
  return pass(0, 8, 0, 8) + pass(4, 8, 0, 8) + pass(0, 4, 4, 8) + pass(2, 4, 0, 4) +
         pass(0, 2, 2, 4) + pass(1, 2, 0, 2) + pass(0, 1, 1, 2);
}

}  // namespace

void CheckPngDataLength(std::string_view bytes, const ImageHeader& header, const std::string& name,
                        const std::string& id) {
  const Reader r(bytes, false, name, id);
  const bool palette = r.Get(25, 1) == 3, interlaced = r.Get(28, 1) == 1;
  ImageHeader rows = header;
  if (palette) rows.channels = 1;  // a palette index is one sample
  const uint64_t expected = PngRawBytes(rows, interlaced);
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return;
  std::vector<unsigned char> out(64 << 10);
  uint64_t total = 0;
  int rc = Z_OK;
  for (uint64_t pos = 8; rc == Z_OK && pos + 12 <= bytes.size();) {
    const uint64_t length = r.Get(pos, 4);
    if (length > bytes.size() - pos - 12) break;  // cut short: the decoder says so
    if (bytes.compare(pos + 4, 4, "IDAT") == 0) {
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + pos + 8));
      z.avail_in = uInt(length);
      while (rc == Z_OK && (z.avail_in > 0 || z.avail_out == 0) && total <= expected) {
        z.next_out = out.data();
        z.avail_out = uInt(out.size());
        rc = inflate(&z, Z_NO_FLUSH);
        total += out.size() - z.avail_out;
        if (rc == Z_BUF_ERROR) rc = Z_OK;  // needs the next IDAT
        if (z.avail_out != 0 && z.avail_in == 0) break;
      }
    }
    if (total > expected) break;
    pos += length + 12;
  }
  inflateEnd(&z);
  if (total > expected)
    throw SampleError(id, "image " + name + " holds more pixel data than its header declares (" +
                              header.Shape() + ": " + std::to_string(expected) +
                              " bytes inflated; the IDAT stream goes on past them)");
}

ImageFormat SniffImageFormat(std::string_view b) {
  if (b.size() >= 8 &&
      b.compare(0, 8, std::string_view(reinterpret_cast<const char*>(kPngSignature), 8)) == 0)
    return ImageFormat::kPng;
  if (b.size() >= 4 && (b.compare(0, 4, std::string_view("II*\0", 4)) == 0 ||
                        b.compare(0, 4, std::string_view("MM\0*", 4)) == 0))
    return ImageFormat::kTiff;
  if (b.size() >= 3 && b.compare(0, 3, "\xFF\xD8\xFF") == 0) return ImageFormat::kJpeg;
  if (b.size() >= 6 && b.compare(0, 6, "\x93NUMPY") == 0) return ImageFormat::kNpy;
  return ImageFormat::kUnknown;
}

std::string_view ImageFormatName(ImageFormat format) {
  switch (format) {
    case ImageFormat::kPng:
      return "PNG";
    case ImageFormat::kTiff:
      return "TIFF";
    case ImageFormat::kJpeg:
      return "JPEG";
    case ImageFormat::kNpy:
      return ".npy";
    default:
      return "unknown";
  }
}

std::string ImageHeader::Shape() const {
  return std::to_string(width) + " x " + std::to_string(height) + " " +
         std::string(ImageFormatName(format)) + ", " + std::to_string(channels) +
         (channels == 1 ? " channel" : " channels") + " of " + std::to_string(bits_per_sample) +
         " bits" + (pages > 1 ? ", " + std::to_string(pages) + " pages" : "");
}

ImageLimits GetImageLimits() { return {max_pixels.load(), max_decoded_bytes.load()}; }

void SetImageLimits(const ImageLimits& limits) {
  max_pixels = limits.max_pixels;
  max_decoded_bytes = limits.max_decoded_bytes;
}

ImageHeader ReadImageHeader(std::string_view bytes, const std::string& name,
                            const std::string& id) {
  const ImageFormat format = SniffImageFormat(bytes);
  const Reader big(bytes, false, name, id);
  ImageHeader h;
  switch (format) {
    case ImageFormat::kPng:
      h = ParsePng(big);
      break;
    case ImageFormat::kTiff:
      h = ParseTiff(Reader(bytes, bytes[0] == 'I', name, id));
      break;
    case ImageFormat::kJpeg:
      h = ParseJpeg(big);
      break;
    case ImageFormat::kNpy:
      big.Fail("is a .npy array, not an image (PNG, TIFF or JPEG)");
    default:
      big.Fail("is not a PNG, TIFF or JPEG image (by its first bytes)");
  }
  if (h.width == 0 || h.height == 0) big.Fail("declares no pixels (" + h.Shape() + ")");
  // PNG's bound on a side (PNG spec 11.2.2), for every format: products stay below 2^62.
  if (h.width > kMaxSide || h.height > kMaxSide)
    big.Fail("declares " + h.Shape() + ", a side over " + std::to_string(kMaxSide));
  if (h.largest_page_pixels == 0) h.largest_page_pixels = h.pixels();
  return h;
}

ImageHeader CheckImageHeader(std::string_view bytes, const std::string& name, const std::string& id,
                             const ImageLimits& limits) {
  const ImageHeader h = ReadImageHeader(bytes, name, id);
  if (h.largest_page_pixels > limits.max_pixels)
    throw SampleError(id, "image " + name + " declares " + h.Shape() + " (" +
                              std::to_string(h.largest_page_pixels) + " pixels" +
                              (h.pages > 1 ? " in its largest page" : "") +
                              "), over the limit of " + std::to_string(limits.max_pixels) +
                              " (--max-image-pixels)");
  return h;
}

void DecodeBudget::Charge(uint64_t bytes, const std::string& name, const std::string& id) {
  used_ = bytes > std::numeric_limits<uint64_t>::max() - used_
              ? std::numeric_limits<uint64_t>::max()
              : used_ + bytes;
  if (used_ > limits_.max_decoded_bytes)
    throw SampleError(id, "image " + name + " brings the sample's decoded images to " +
                              std::to_string(used_) + " bytes, over the limit of " +
                              std::to_string(limits_.max_decoded_bytes) + " (--max-decoded-bytes)");
}

}  // namespace textile::io
