#pragma once

#include <cstdint>
#include <string>
#include <string_view>

// What an image file declares before it is decoded, and the limits it is checked against
// (docs/operations.md, "Limits on untrusted images"). A few kilobytes of deflate can declare
// gigapixels, so every reader of untrusted bytes (catalogue files, uploads, surface
// directories) reads the header here first: the bytes' signature picks the decoder (only PNG,
// TIFF and JPEG reach one), and the declared size is checked before a pixel is allocated.
namespace textile::io {

enum class ImageFormat { kUnknown, kPng, kTiff, kJpeg, kNpy };

// The format the first bytes name: PNG's 8-byte signature (PNG spec 5.2), TIFF's "II*\0" or
// "MM\0*" (TIFF 6.0, section 2), JPEG's FF D8 FF (ITU T.81, B.1.1.2: SOI, then a marker),
// NumPy's "\x93NUMPY". Anything else is kUnknown: no decoder is asked to guess.
ImageFormat SniffImageFormat(std::string_view bytes);
std::string_view ImageFormatName(ImageFormat format);  // "PNG", "TIFF", "JPEG", ".npy", "unknown"

struct ImageHeader {
  ImageFormat format = ImageFormat::kUnknown;
  uint64_t width = 0, height = 0;  // of the image a decoder reads (a TIFF's first page)
  int channels = 0;                // samples per pixel (a PNG palette counts as 3)
  int bits_per_sample = 0;
  int pages = 1;                     // TIFF: the IFDs in the file
  uint64_t largest_page_pixels = 0;  // TIFF: the largest page's width x height; else pixels()
  uint64_t pixels() const { return width * height; }
  // What the readers hold per image: linear RGB float (CV_32FC3), 12 bytes a pixel.
  uint64_t decoded_bytes() const { return pixels() * 12; }
  std::string Shape() const;  // "20000 x 20000 PNG, 1 channel of 8 bits"
};

// 64 Mi pixels per image: a DiLiGenT capture (612 x 512) a hundred times over.
inline constexpr uint64_t kDefaultMaxImagePixels = uint64_t{64} << 20;
// 2 GiB of decoded images per sample or request: DiLiGenT's 96 captures take 361 MB.
inline constexpr uint64_t kDefaultMaxDecodedBytes = uint64_t{2} << 30;

struct ImageLimits {
  uint64_t max_pixels = kDefaultMaxImagePixels;          // each image (--max-image-pixels)
  uint64_t max_decoded_bytes = kDefaultMaxDecodedBytes;  // all of a sample's (--max-decoded-bytes)
};

// The process's limits, which every reader applies: the defaults above until a program sets
// them from its flags (tools::AddImageLimitFlags), before it reads any file.
ImageLimits GetImageLimits();
void SetImageLimits(const ImageLimits& limits);

// The header of the image in `bytes`, read without decoding: a PNG's IHDR, every IFD of a TIFF
// (ImageWidth, ImageLength, BitsPerSample, SamplesPerPixel), a JPEG's SOF. Throws SampleError
// naming `id` and `name` when the bytes are none of PNG, TIFF or JPEG, when the header is cut
// short or malformed, or when it declares a bit depth or a channel count no reader decodes.
ImageHeader ReadImageHeader(std::string_view bytes, const std::string& name, const std::string& id);

// ReadImageHeader, then the pixel limit (every page of a TIFF): the SampleError names the file,
// the declared size and the limit.
ImageHeader CheckImageHeader(std::string_view bytes, const std::string& name, const std::string& id,
                             const ImageLimits& limits = GetImageLimits());

// For a PNG that passed CheckImageHeader: its IDAT data, inflated in 64 KB pieces and counted,
// holds no more than the rows its header declares (PNG spec 7.2, 8.2: a filter byte and the
// packed samples per row, per Adam7 pass when interlaced). libpng reads past its rows an IDAT
// that goes on (a warning, "Too much image data"): 400 MB of zeros behind a 16 x 16 header took
// it seconds. Throws SampleError naming `name`; a stream that is corrupt or cut short is left
// to the decoder, which reports it.
void CheckPngDataLength(std::string_view bytes, const ImageHeader& header, const std::string& name,
                        const std::string& id);

// The decoded bytes one sample's (or one request's) images may take together, charged from
// their headers before any of them is decoded.
class DecodeBudget {
 public:
  explicit DecodeBudget(const ImageLimits& limits = GetImageLimits()) : limits_(limits) {}
  // Adds `bytes` for the file `name`; throws SampleError naming it, the total and the limit
  // when the sample's images would take more than limits.max_decoded_bytes.
  void Charge(uint64_t bytes, const std::string& name, const std::string& id);
  uint64_t used() const { return used_; }

 private:
  ImageLimits limits_;
  uint64_t used_ = 0;
};

}  // namespace textile::io
