#include "indexer/io/image_header.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>
#include <opencv2/imgcodecs.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "indexer/io/npy.h"
#include "tests/testing/temp_dir.h"

namespace textile {
namespace {
namespace fs = std::filesystem;

// A zlib stream of `total` zero bytes, deflated piece by piece (never held whole).
std::string DeflatedZeros(uint64_t total, int level = 9) {
  z_stream z{};
  deflateInit(&z, level);
  std::vector<unsigned char> in(1 << 20, 0), out(1 << 20);
  std::string stream;
  for (uint64_t left = total;;) {
    const uInt n = uInt(std::min<uint64_t>(left, in.size()));
    left -= n;
    z.next_in = in.data();
    z.avail_in = n;
    const int flush = left == 0 ? Z_FINISH : Z_NO_FLUSH;
    int rc;
    do {
      z.next_out = out.data();
      z.avail_out = uInt(out.size());
      rc = deflate(&z, flush);
      stream.append(reinterpret_cast<char*>(out.data()), out.size() - z.avail_out);
    } while (z.avail_out == 0);
    if (rc == Z_STREAM_END) break;
  }
  deflateEnd(&z);
  return stream;
}

void Be32(std::string* s, uint32_t v) {
  for (int k = 3; k >= 0; --k) s->push_back(char(v >> (8 * k)));
}

std::string Chunk(const std::string& tag, const std::string& body) {
  std::string out;
  Be32(&out, uint32_t(body.size()));
  out += tag + body;
  Be32(&out,
       uint32_t(crc32(crc32(0, nullptr, 0), reinterpret_cast<const Bytef*>((tag + body).data()),
                      uInt(tag.size() + body.size()))));
  return out;
}

// A PNG of zeros whose IHDR declares width x height (depth, colour type) and whose IDAT holds
// `idat` (by default the zeros the header asks for: a deflate bomb when the size is large).
std::string Png(uint32_t width, uint32_t height, int depth, int colour, const std::string& idat) {
  std::string ihdr;
  Be32(&ihdr, width);
  Be32(&ihdr, height);
  ihdr += {char(depth), char(colour), 0, 0, 0};
  return std::string("\x89PNG\r\n\x1a\n", 8) + Chunk("IHDR", ihdr) + Chunk("IDAT", idat) +
         Chunk("IEND", "");
}

struct TiffPage {
  uint32_t width, height;
  int samples, bits;
};

// A little-endian TIFF (TIFF 6.0): one IFD per page, each with one uncompressed strip of zeros,
// BitsPerSample as `samples` SHORTs.
std::string Tiff(const std::vector<TiffPage>& pages) {
  std::string out("II*\0\x08\0\0\0", 8);
  const auto put = [&](uint64_t v, int n) {
    for (int k = 0; k < n; ++k) out.push_back(char(v >> (8 * k)));
  };
  for (size_t p = 0; p < pages.size(); ++p) {
    const TiffPage& g = pages[p];
    const uint64_t strip = uint64_t(g.width) * g.height * g.samples * g.bits / 8;
    const uint64_t ifd = out.size(), bits_at = ifd + 2 + 12 * 9 + 4;
    const uint64_t strip_at = bits_at + 2 * g.samples;
    const uint64_t next = p + 1 < pages.size() ? strip_at + std::min<uint64_t>(strip, 4096) : 0;
    put(9, 2);
    const auto entry = [&](int tag, int type, uint64_t count, uint64_t value) {
      put(tag, 2), put(type, 2), put(count, 4), put(value, 4);
    };
    entry(256, 4, 1, g.width);
    entry(257, 4, 1, g.height);
    entry(258, 3, g.samples,
          g.samples <= 2 ? g.bits | (g.samples == 2 ? g.bits << 16 : 0) : bits_at);
    entry(259, 3, 1, 1);
    entry(262, 3, 1, g.samples >= 3 ? 2 : 1);
    entry(273, 4, 1, strip_at);
    entry(277, 3, 1, g.samples);
    entry(278, 4, 1, g.height);
    entry(279, 4, 1, strip);
    put(next, 4);
    for (int s = 0; s < g.samples; ++s) put(g.bits, 2);
    out.append(std::min<uint64_t>(strip, 4096), '\0');  // a huge page's strip is left short
  }
  return out;
}

std::string Encode(const std::string& ext, const cv::Mat& image) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes));
  return std::string(bytes.begin(), bytes.end());
}

// What a call threw, or "" when it returned.
std::string Refusal(const std::function<void()>& call) {
  try {
    call();
  } catch (const SampleError& e) {
    return e.what();
  }
  return "";
}

// Runs `child` in a child process whose address space may grow by at most `extra` bytes
// (RLIMIT_AS), and returns its exit status after checking that it ended within `seconds`. A
// decode that allocated for a declared size beyond that fails the allocation. Under
// AddressSanitizer (which reserves terabytes of shadow memory) the limit is left out.
int RunUnderMemoryLimit(const std::function<int()>& child, uint64_t extra, double seconds = 5) {
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
#if !defined(__SANITIZE_ADDRESS__)
    long pages = 0;
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
      std::fclose(f);
    }
    const rlim_t limit = rlim_t(pages) * sysconf(_SC_PAGESIZE) + extra;
    const rlimit r{limit, limit};
    setrlimit(RLIMIT_AS, &r);
#endif
    _exit(child());
  }
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
            seconds);
  EXPECT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// `call` ends, within 5 s and 256 MB of address space, in a SampleError containing `needle`.
void ExpectRefusedSmall(const std::function<void()>& call, const std::string& needle) {
  const int code = RunUnderMemoryLimit(
      [&] {
        try {
          call();
          return 1;  // decoded: not refused
        } catch (const SampleError& e) {
          if (std::string(e.what()).find(needle) != std::string::npos) return 0;
          std::fprintf(stderr, "refused, but: %s\n", e.what());
          return 2;
        } catch (const std::exception& e) {
          std::fprintf(stderr, "not a refusal: %s\n", e.what());
          return 3;
        }
      },
      uint64_t{256} << 20);
  EXPECT_EQ(code, 0) << "1: decoded, 2: refused for another cause, 3: another error; wanted "
                     << needle;
}

TEST(ImageHeader, TheSignaturePicksTheFormat) {
  EXPECT_EQ(io::SniffImageFormat(Encode(".png", cv::Mat(4, 4, CV_8UC1))), io::ImageFormat::kPng);
  EXPECT_EQ(io::SniffImageFormat(Encode(".tif", cv::Mat(4, 4, CV_8UC1))), io::ImageFormat::kTiff);
  EXPECT_EQ(io::SniffImageFormat(Encode(".jpg", cv::Mat(4, 4, CV_8UC1))), io::ImageFormat::kJpeg);
  EXPECT_EQ(io::SniffImageFormat(std::string("MM\0*", 4)), io::ImageFormat::kTiff);
  EXPECT_EQ(io::SniffImageFormat("\x93NUMPY\x01\x00"), io::ImageFormat::kNpy);
  EXPECT_EQ(io::SniffImageFormat(Encode(".bmp", cv::Mat(4, 4, CV_8UC1))),
            io::ImageFormat::kUnknown);
  EXPECT_EQ(io::SniffImageFormat("NITF02.10"), io::ImageFormat::kUnknown);
  EXPECT_EQ(io::SniffImageFormat(""), io::ImageFormat::kUnknown);
}

// Formats OpenCV (and GDAL behind it) would read are refused by name before any decoder.
TEST(ImageHeader, OtherFormatsAreRefusedByName) {
  const std::string bmp = Encode(".bmp", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  const std::string e = Refusal([&] { io::DecodeLinearImage(bmp, "scan.bmp", "s"); });
  EXPECT_NE(e.find("scan.bmp is not a PNG, TIFF or JPEG image"), std::string::npos) << e;
  EXPECT_NE(Refusal([] {
              io::DecodeLinearImage("\x93NUMPY\x01\x00v\x00", "a.png", "s");
            }).find(".npy array"),
            std::string::npos);
  const std::string pgm = Encode(".pgm", cv::Mat(4, 4, CV_8UC1));
  EXPECT_NE(Refusal([&] { io::DecodeLinearImageOpenCv(pgm, "x.pgm", "s"); }).find("x.pgm"),
            std::string::npos);
}

TEST(ImageHeader, ReadsWhatEachHeaderDeclares) {
  const io::ImageHeader grey =
      io::ReadImageHeader(Encode(".png", cv::Mat(5, 7, CV_8UC1)), "g", "s");
  EXPECT_EQ(grey.format, io::ImageFormat::kPng);
  EXPECT_EQ(grey.width, 7u);
  EXPECT_EQ(grey.height, 5u);
  EXPECT_EQ(grey.channels, 1);
  EXPECT_EQ(grey.bits_per_sample, 8);
  const io::ImageHeader rgb16 =
      io::ReadImageHeader(Encode(".png", cv::Mat(3, 9, CV_16UC3)), "r", "s");
  EXPECT_EQ(rgb16.channels, 3);
  EXPECT_EQ(rgb16.bits_per_sample, 16);
  const io::ImageHeader tif =
      io::ReadImageHeader(Encode(".tif", cv::Mat(6, 11, CV_16UC3)), "t", "s");
  EXPECT_EQ(tif.format, io::ImageFormat::kTiff);
  EXPECT_EQ(tif.width, 11u);
  EXPECT_EQ(tif.height, 6u);
  EXPECT_EQ(tif.channels, 3);
  EXPECT_EQ(tif.bits_per_sample, 16);
  EXPECT_EQ(tif.pages, 1);
  const io::ImageHeader jpg =
      io::ReadImageHeader(Encode(".jpg", cv::Mat(13, 17, CV_8UC3)), "j", "s");
  EXPECT_EQ(jpg.format, io::ImageFormat::kJpeg);
  EXPECT_EQ(jpg.width, 17u);
  EXPECT_EQ(jpg.height, 13u);
  EXPECT_EQ(jpg.channels, 3);
  // A big-endian TIFF, as the Brodatz scans are stored.
  const io::ImageHeader mm =
      io::ReadImageHeader(std::string("MM\0*\0\0\0\x08\0\x02\x01\x00\0\x03\0\0\0\x01\x02\x00\0\0"
                                      "\x01\x01\0\x04\0\0\0\x01\0\0\x01\x80\0\0\0\0",
                                      38),
                          "mm.tif", "s");
  EXPECT_EQ(mm.width, 512u);
  EXPECT_EQ(mm.height, 384u);
}

// A header that declares more pixels than the limit: refused from the header alone, the
// message naming the file, the declared size and the limit, before anything is allocated.
TEST(ImageHeader, DeclaredHugeHeadersAreRefusedFast) {
  const std::string limit = "over the limit of " + std::to_string(io::kDefaultMaxImagePixels);
  const std::string rgb16 = Png(12000, 12000, 16, 2, DeflatedZeros(1000));
  ExpectRefusedSmall([&] { io::DecodeLinearImage(rgb16, "rgb16.png", "s"); },
                     "rgb16.png declares 12000 x 12000 PNG, 3 channels of 16 bits (144000000 "
                     "pixels), " +
                         limit);
  const std::string tif = Tiff({{30000, 30000, 3, 8}});
  ExpectRefusedSmall([&] { io::DecodeLinearImageOpenCv(tif, "big.tif", "s"); },
                     "big.tif declares 30000 x 30000 TIFF, 3 channels of 8 bits");
  // The fuzzer's 164 bytes: 146 bits per sample, which no reader decodes.
  const std::string bits146 = Tiff({{30000, 30000, 3, 146}});
  ExpectRefusedSmall([&] { io::DecodeLinearImage(bits146, "odd.tif", "s"); },
                     "odd.tif declares 146 bits per sample");
  std::string jpeg("\xFF\xD8\xFF\xC0\x00\x11\x08\xEA\x60\xEA\x60\x03", 12);
  jpeg.append(16, '\0');
  ExpectRefusedSmall([&] { io::DecodeLinearImage(jpeg, "big.jpg", "s"); },
                     "big.jpg declares 60000 x 60000 JPEG");
}

// 20000 x 20000 zeros in ~389 KB: the whole stream is there, only the header gives it away.
TEST(ImageHeader, DeflateBombsAreRefusedFromTheirHeader) {
  const std::string bomb = Png(20000, 20000, 8, 0, DeflatedZeros(uint64_t{20001} * 20000));
  EXPECT_LT(bomb.size(), 500000u);
  ExpectRefusedSmall([&] { io::DecodeLinearImage(bomb, "bomb.png", "s"); },
                     "bomb.png declares 20000 x 20000 PNG, 1 channel of 8 bits (400000000 pixels)");
  ExpectRefusedSmall([&] { io::DecodeMask(bomb, "mask.png", "s"); }, "mask.png declares");
  // Below a lower limit (--max-image-pixels), a bomb of the captures' own size is refused too.
  const std::string small = Png(3000, 3000, 16, 2, DeflatedZeros(uint64_t{18001} * 3000));
  io::ImageLimits limits;
  limits.max_pixels = 1 << 20;
  io::SetImageLimits(limits);
  ExpectRefusedSmall([&] { io::DecodeLinearImage(small, "s.png", "s"); },
                     "(9000000 pixels), over the limit of 1048576 (--max-image-pixels)");
  io::SetImageLimits({});
  EXPECT_EQ(io::DecodeLinearImage(small, "s.png", "s").size(), cv::Size(3000, 3000));
}

// An IDAT that inflates to 400 MB behind a 16 x 16 header: the fast path inflates into a
// buffer of the header's size (libdeflate stops there), and before libpng (which would read
// on past its rows) the stream is counted up to that size: refused, fast and small.
TEST(ImageHeader, AnIdatPastItsHeaderIsRefused) {
  const std::string png = Png(16, 16, 8, 0, DeflatedZeros(uint64_t{400} << 20));
  const std::string why =
      "long.png holds more pixel data than its header declares (16 x 16 PNG, "
      "1 channel of 8 bits: 272 bytes inflated";
  ExpectRefusedSmall([&] { io::DecodeLinearImage(png, "long.png", "s"); }, why);
  ExpectRefusedSmall([&] { io::DecodeLinearImageOpenCv(png, "long.png", "s"); }, why);
  ExpectRefusedSmall([&] { io::DecodeMask(png, "long.png", "s"); }, why);
  // Interlaced (Adam7) and palette rows are counted as libpng reads them: exactly their
  // stream decodes.
  for (const auto& [colour, depth, interlace] :
       {std::tuple{3, 4, 0}, {2, 16, 1}, {3, 1, 1}, {6, 8, 1}}) {
    const uint32_t w = 13, h = 7;
    const int channels = colour == 2 ? 3 : colour == 6 ? 4 : 1;
    uint64_t raw = 0;
    const int x0[] = {0, 4, 0, 2, 0, 1, 0}, dx[] = {8, 8, 4, 4, 2, 2, 1};
    const int y0[] = {0, 0, 4, 0, 2, 0, 1}, dy[] = {8, 8, 8, 4, 4, 2, 2};
    for (int p = 0; p < (interlace ? 7 : 1); ++p) {
      const uint32_t cols =
          interlace ? (w > uint32_t(x0[p]) ? (w - x0[p] + dx[p] - 1) / dx[p] : 0) : w;
      const uint32_t rows =
          interlace ? (h > uint32_t(y0[p]) ? (h - y0[p] + dy[p] - 1) / dy[p] : 0) : h;
      if (cols && rows) raw += rows * (1 + (uint64_t(cols) * channels * depth + 7) / 8);
    }
    std::string ihdr;
    Be32(&ihdr, w);
    Be32(&ihdr, h);
    ihdr += {char(depth), char(colour), 0, 0, char(interlace)};
    const std::string plte = colour == 3 ? Chunk("PLTE", std::string(3 << depth, '\x40')) : "";
    const auto file = [&](uint64_t n) {
      return std::string("\x89PNG\r\n\x1a\n", 8) + Chunk("IHDR", ihdr) + plte +
             Chunk("IDAT", DeflatedZeros(n)) + Chunk("IEND", "");
    };
    SCOPED_TRACE(std::to_string(colour) + "/" + std::to_string(depth) + "/" +
                 std::to_string(interlace));
    EXPECT_EQ(io::DecodeLinearImage(file(raw), "ok.png", "s").size(), cv::Size(w, h));
    EXPECT_NE(Refusal([&] {
                io::DecodeLinearImage(file(raw + 1), "more.png", "s");
              }).find("more pixel data than its header declares"),
              std::string::npos);
  }
}

TEST(ImageHeader, SixteenBitRgbWithinTheLimitDecodes) {
  cv::Mat bgr(40, 60, CV_16UC3, cv::Scalar(1000, 20000, 65535));
  const std::string png = Encode(".png", bgr);
  const io::ImageHeader h = io::CheckImageHeader(png, "c.png", "s");
  EXPECT_EQ(h.decoded_bytes(), 40u * 60 * 12);
  const cv::Mat rgb = io::DecodeLinearImage(png, "c.png", "s");
  EXPECT_FLOAT_EQ(rgb.at<cv::Vec3f>(3, 4)[0], 1.0f);
  EXPECT_FLOAT_EQ(rgb.at<cv::Vec3f>(3, 4)[2], 1000.0f / 65535.0f);
}

// Every page of a TIFF is read and checked; the decoders read the first.
TEST(ImageHeader, MultiPageTiffs) {
  const std::string two = Tiff({{8, 6, 1, 8}, {4, 4, 3, 16}});
  const io::ImageHeader h = io::CheckImageHeader(two, "two.tif", "s");
  EXPECT_EQ(h.pages, 2);
  EXPECT_EQ(h.width, 8u);
  EXPECT_EQ(io::DecodeLinearImage(two, "two.tif", "s").size(), cv::Size(8, 6));
  const std::string hidden = Tiff({{8, 6, 1, 8}, {40000, 40000, 1, 8}});
  ExpectRefusedSmall([&] { io::DecodeLinearImage(hidden, "hidden.tif", "s"); },
                     "hidden.tif declares 8 x 6 TIFF, 1 channel of 8 bits, 2 pages (1600000000 "
                     "pixels in its largest page)");
  const std::string odd = Tiff({{8, 6, 1, 8}, {4, 4, 1, 12}});
  EXPECT_NE(Refusal([&] { io::ReadImageHeader(odd, "odd.tif", "s"); }).find("12 bits per sample"),
            std::string::npos);
  // A second ImageWidth (libtiff keeps the first: 20000 wide, not 1), and a width of two values.
  std::string twice = Tiff({{20000, 8, 1, 8}});
  const size_t compression = 8 + 2 + 12 * 3;  // entry 259 becomes a second 256
  twice.replace(compression, 12,
                std::string("\x00\x01\x03\x00\x01\x00\x00\x00\x01\x00\x00\x00", 12));
  EXPECT_NE(Refusal([&] {
              io::ReadImageHeader(twice, "twice.tif", "s");
            }).find("declares TIFF field 256 twice in one IFD"),
            std::string::npos);
  std::string pair = Tiff({{8, 6, 1, 8}});
  pair[8 + 2 + 4] = 2;  // ImageWidth's count
  EXPECT_NE(
      Refusal([&] { io::ReadImageHeader(pair, "pair.tif", "s"); }).find("more than one value"),
      std::string::npos);
  // A tile far larger than its page: the decoders would allocate the tile.
  std::string tiled = Tiff({{8, 6, 1, 8}});
  const size_t rows_per_strip = 8 + 2 + 12 * 7;  // entry 278 becomes TileWidth (322)
  tiled[rows_per_strip] = char(322 & 0xff);
  tiled[rows_per_strip + 1] = char(322 >> 8);
  tiled[rows_per_strip + 8] = 0;
  tiled[rows_per_strip + 10] = 1;  // 65536
  EXPECT_NE(Refusal([&] {
              io::ReadImageHeader(tiled, "tiled.tif", "s");
            }).find("declares TIFF tiles of 65536 x 0 for a page of 8 x 6"),
            std::string::npos);
  std::string loop = Tiff({{8, 6, 1, 8}});
  loop[8 + 2 + 12 * 9] = 8;  // the next IFD is the first again
  EXPECT_NE(Refusal([&] { io::ReadImageHeader(loop, "loop.tif", "s"); }).find("loop of TIFF IFDs"),
            std::string::npos);
}

TEST(ImageHeader, CutShortHeadersAreRefused) {
  const std::string png = Encode(".png", cv::Mat(4, 4, CV_8UC1));
  for (size_t n : {8, 20, 28}) {
    const std::string e = Refusal([&] { io::ReadImageHeader(png.substr(0, n), "cut.png", "s"); });
    EXPECT_NE(e.find("cut.png is cut short"), std::string::npos) << n << ": " << e;
  }
  const std::string tif = Tiff({{8, 6, 1, 8}});
  EXPECT_NE(
      Refusal([&] { io::ReadImageHeader(tif.substr(0, 40), "cut.tif", "s"); }).find("cut short"),
      std::string::npos);
  EXPECT_NE(Refusal([] {
              io::ReadImageHeader("\xFF\xD8\xFF\xE0\x00\x10JFIF", "cut.jpg", "s");
            }).find("cut short"),
            std::string::npos);
}

// One sample's images: each header checked, all of one size, the decoded bytes within the
// budget, before any is decoded (the second image below is corrupt past its header, so a
// refusal that names its size was made before decoding it).
TEST(ImageHeader, ASampleIsCheckedWholeBeforeDecoding) {
  const testing::TempDir temp("image_header_sample");
  const fs::path dir = temp / "s";
  fs::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
  };
  write("a.png", Encode(".png", cv::Mat(20, 30, CV_16UC3, cv::Scalar::all(100))));
  write("b.png", Png(31, 20, 16, 2, "not deflate"));
  write("c.png", Encode(".png", cv::Mat(20, 30, CV_16UC3, cv::Scalar::all(300))));
  write("filenames.txt", "a.png\nb.png\nc.png\n");
  write("light_directions.txt", "0 0 1\n0.5 0 1\n0 0.5 1\n");
  std::string e = Refusal([&] { io::ReadPhotometricSample(dir, "s"); });
  EXPECT_NE(e.find("image size mismatch: b.png declares 31x20, a.png 30x20"), std::string::npos)
      << e;
  write("b.png", Encode(".png", cv::Mat(20, 30, CV_16UC3, cv::Scalar::all(200))));
  EXPECT_EQ(io::ReadPhotometricSample(dir, "s").images.size(), 3u);
  io::ImageLimits limits;
  limits.max_decoded_bytes = 2 * 20 * 30 * 12;  // two of the three images
  io::SetImageLimits(limits);
  e = Refusal([&] { io::ReadPhotometricSample(dir, "s"); });
  io::SetImageLimits({});
  EXPECT_NE(e.find("image c.png brings the sample's decoded images to 21600 bytes, over the "
                   "limit of 14400 (--max-decoded-bytes)"),
            std::string::npos)
      << e;
  write("mask.png", Png(20000, 20000, 8, 0, "x"));
  e = Refusal([&] { io::ReadPhotometricSample(dir, "s"); });
  EXPECT_NE(e.find("mask.png declares 20000 x 20000"), std::string::npos) << e;
}

TEST(ImageHeader, NpyShapesOverTheLimitAreRefused) {
  const testing::TempDir temp("image_header_npy");
  io::WriteNpy(temp / "a.npy", cv::Mat(30, 40, CV_32FC3, cv::Scalar::all(0.5)));
  EXPECT_EQ(io::ReadNpy(temp / "a.npy").size(), cv::Size(40, 30));
  io::ImageLimits limits;
  limits.max_pixels = 1000;
  io::SetImageLimits(limits);
  try {
    io::ReadNpy(temp / "a.npy");
    ADD_FAILURE() << "read past the limit";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("declares 1200 pixels, over the limit of 1000"),
              std::string::npos)
        << e.what();
  }
  io::SetImageLimits({});
}

}  // namespace
}  // namespace textile
