#include "query/search/query_featurizer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/core/sample_error.h"
#include "indexer/features/feature_proto.h"
#include "indexer/features/featurise.h"
#include "indexer/photometric/surface_from_path.h"

namespace textile::query {
namespace fs = std::filesystem;
namespace {

// A directory of its own per upload, removed when the query is featurised.
class ScratchDir {
 public:
  explicit ScratchDir(const fs::path& root) {
    static std::atomic<uint64_t> counter{0};
    path_ = root / ("upload-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string Number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

}  // namespace

std::string ImageExtension(const std::string& bytes) {
  if (bytes.size() >= 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) return ".png";
  if (bytes.size() >= 4 &&
      (bytes.compare(0, 4, std::string("II*\0", 4)) == 0 ||
       bytes.compare(0, 4, std::string("MM\0*", 4)) == 0))
    return ".tif";
  return "";
}

std::string ResampleImage(const std::string& bytes, double zoom, bool mask, const std::string& id) {
  const std::string ext = ImageExtension(bytes);
  const cv::Mat buffer(1, int(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  const cv::Mat image = ext.empty() ? cv::Mat() : cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw SampleError(id, "the uploaded image does not decode as PNG or TIFF");
  const cv::Size size(std::max(1, int(std::lround(image.cols * zoom))),
                      std::max(1, int(std::lround(image.rows * zoom))));
  const int interpolation = mask ? cv::INTER_NEAREST : zoom < 1 ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::Mat resized;
  cv::resize(image, resized, size, 0, 0, interpolation);
  std::vector<uchar> out;
  if (!cv::imencode(ext == ".png" ? ".png" : ".tiff", resized, out))
    throw SampleError(id, "cannot encode the uploaded image resampled by " + Number(zoom));
  return std::string(out.begin(), out.end());
}

QueryFeaturizer::QueryFeaturizer(fs::path scratch_dir, photometric::ReconstructOptions defaults)
    : scratch_dir_(std::move(scratch_dir)), defaults_(defaults) {}

QueryVectors QueryFeaturizer::Featurise(const fs::path& path, const std::string& id,
                                        const photometric::ReconstructOptions& options) const {
  const Surface surface = photometric::SurfaceFromPath(path, id, options);
  QueryVectors out;
  for (const proto::FeatureVector& p : features::Featurise(surface))
    out[{p.method(), p.data()}].assign(p.values().begin(), p.values().end());
  return out;
}

QueryVectors QueryFeaturizer::FromImage(const std::string& bytes, const std::string& id,
                                        double zoom) const {
  const std::string ext = ImageExtension(bytes);
  if (ext.empty()) throw SampleError(id, "the uploaded image is neither PNG nor TIFF");
  ScratchDir dir(scratch_dir_);
  const fs::path file = dir.path() / ("image" + ext);
  WriteFile(file, zoom == 1 ? bytes : ResampleImage(bytes, zoom, false, id));
  return Featurise(file, id, defaults_);
}

QueryVectors QueryFeaturizer::FromCapture(const v1::PhotometricCapture& capture,
                                          const std::string& id, double zoom) const {
  if (capture.images_size() < 3)
    throw SampleError(id, "a photometric capture needs at least 3 images, got " +
                              std::to_string(capture.images_size()));
  if (capture.lights_size() != capture.images_size())
    throw SampleError(id, std::to_string(capture.images_size()) + " images but " +
                              std::to_string(capture.lights_size()) + " light directions");
  photometric::ReconstructOptions options = defaults_;
  try {
    if (!capture.ps_method().empty())
      options.ps.method = photometric::ParsePsMethod(capture.ps_method());
    if (!capture.integrator().empty())
      options.integrator = photometric::ParseIntegrator(capture.integrator());
  } catch (const std::exception& e) {
    throw SampleError(id, e.what());
  }
  ScratchDir dir(scratch_dir_);
  std::ofstream names(dir.path() / "filenames.txt"), lights(dir.path() / "light_directions.txt");
  bool intensities = false;
  for (const v1::CaptureLight& l : capture.lights()) intensities |= l.r() != 0 || l.g() != 0 || l.b() != 0;
  std::ofstream rgb;
  if (intensities) rgb.open(dir.path() / "light_intensities.txt");
  for (int i = 0; i < capture.images_size(); ++i) {
    const std::string ext = ImageExtension(capture.images(i));
    if (ext.empty())
      throw SampleError(id, "capture image " + std::to_string(i) + " is neither PNG nor TIFF");
    char name[32];
    std::snprintf(name, sizeof(name), "%03d%s", i + 1, ext.c_str());
    WriteFile(dir.path() / name,
              zoom == 1 ? capture.images(i) : ResampleImage(capture.images(i), zoom, false, id));
    names << name << "\n";
    const v1::CaptureLight& l = capture.lights(i);
    lights << Number(l.x()) << " " << Number(l.y()) << " " << Number(l.z()) << "\n";
    if (intensities) rgb << Number(l.r()) << " " << Number(l.g()) << " " << Number(l.b()) << "\n";
  }
  names.close();
  lights.close();
  rgb.close();
  if (!capture.mask().empty()) {
    if (ImageExtension(capture.mask()) != ".png")
      throw SampleError(id, "the capture's mask is not a PNG");
    WriteFile(dir.path() / "mask.png",
              zoom == 1 ? capture.mask() : ResampleImage(capture.mask(), zoom, true, id));
  }
  return Featurise(dir.path(), id, options);
}

}  // namespace textile::query
