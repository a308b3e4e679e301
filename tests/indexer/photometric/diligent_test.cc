// Accuracy on the real DiLiGenT captures in ../shared.
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "indexer/io/npy.h"
#include "indexer/io/diligent_format.h"
#include "indexer/photometric/normal_error.h"
#include "indexer/photometric/photometric_stereo.h"

namespace textile::photometric {
namespace {
namespace fs = std::filesystem;

const fs::path kDiligent = "../shared/data/diligent";

// Woodham least squares, all 96 images, and the best public robust peer
// measured here (sparse Bayesian learning, Matsushita et al.).
const std::map<std::string, double> kLeastSquaresBaseline = {{"ball", 4.17}, {"cat", 8.41}};
const std::map<std::string, double> kRobustPeer = {{"ball", 2.30}, {"cat", 7.04}};

struct Errors {
  double ls, robust;
};

Errors Measure(const fs::path& dir) {
  const std::string name = dir.filename().string();
  const PhotometricSample sample = io::ReadPhotometricSample(dir, name);
  const cv::Mat gt = io::ReadNpy(dir / "normal_gt.npy");
  PsOptions options;
  const double ls = MeanAngularErrorDeg(SolvePhotometricStereo(sample, options).normal, gt, sample.mask);
  options.method = PsMethod::kRobust;
  const double robust =
      MeanAngularErrorDeg(SolvePhotometricStereo(sample, options).normal, gt, sample.mask);
  std::printf("%s: ls %.2f deg, robust %.2f deg\n", name.c_str(), ls, robust);
  return {ls, robust};
}

// Skipped when ../shared/data/diligent is absent; fails when it is there without every object the
// baseline names (and its ground truth).
TEST(Diligent, EveryObjectMatchesBaselineAndRobustBeatsIt) {
  if (!fs::is_directory(kDiligent)) GTEST_SKIP() << kDiligent << " absent";
  std::set<std::string> measured;
  for (const auto& entry : fs::directory_iterator(kDiligent)) {
    if (!fs::exists(entry.path() / "normal_gt.npy")) continue;
    const Errors e = Measure(entry.path());
    std::string object = entry.path().filename().string();
    object = object.substr(0, object.size() - (object.ends_with("PNG") ? 3 : 0));
    if (kLeastSquaresBaseline.count(object)) {
      EXPECT_NEAR(e.ls, kLeastSquaresBaseline.at(object), 0.15) << object;
    }
    if (kRobustPeer.count(object)) {
      EXPECT_LT(e.robust, kRobustPeer.at(object)) << object;
    }
    EXPECT_LT(e.robust, e.ls) << object;
    measured.insert(object);
  }
  for (const auto& [object, baseline] : kLeastSquaresBaseline)
    EXPECT_TRUE(measured.count(object)) << kDiligent << " lacks " << object << "PNG/normal_gt.npy";
}

}  // namespace
}  // namespace textile::photometric
