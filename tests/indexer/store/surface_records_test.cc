// Maps in the store equal the files textile-reconstruct writes (io::WriteSurface): the PNG pixels,
// the maps.json numbers, and every file of a surface rebuilt from the store, byte for byte.
#include "indexer/store/surface_records.h"

#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "indexer/io/surface_io.h"
#include "indexer/photometric/reconstruct.h"
#include "indexer/store/feature_store.h"
#include "tests/testing/read_file.h"
#include "tests/testing/synthetic_capture.h"
#include "tests/testing/temp_dir.h"

namespace textile::store {
namespace {
namespace fs = std::filesystem;

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

Surface ReconstructedSurface(bool albedo_only) {
  textile::testing::Heightfield field;
  field.size = 40;
  PhotometricSample sample = textile::testing::Capture(
      field, textile::testing::RingOfLights(4, 40), {.noise_sigma = 0.003}, "weave");
  // A mask with a hole, so the mask map and p, q, g outside it are exercised.
  cv::circle(sample.mask, {12, 20}, 5, cv::Scalar(0), cv::FILLED);
  if (albedo_only) {
    sample.albedo_only = true;
    sample.images.resize(1);
    sample.light_directions.clear();
  }
  photometric::ReconstructOptions options;
  options.ps.method = photometric::PsMethod::kRobust;
  return photometric::Reconstruct(sample, options);
}

SampleRecords Records(const Surface& surface, MapEncoding encoding, bool float_maps = true) {
  SampleRecords r;
  r.meta.set_id(surface.id);
  r.meta.set_width(surface.width());
  r.meta.set_height(surface.height_px());
  r.meta.set_has_geometry(surface.has_geometry);
  r.maps = EncodeSurfaceMaps(surface, encoding, float_maps);
  return r;
}

std::unique_ptr<FeatureStore> Reopen(const fs::path& db) {
  StoreOptions read_only;
  read_only.read_only = true;
  return FeatureStore::Open(db, read_only);
}

class SurfaceRecords : public ::testing::TestWithParam<std::tuple<bool, MapEncoding>> {
 protected:
  textile::testing::TempDir tmp_{"surface_records"};
};

TEST_P(SurfaceRecords, MapsReadBackEqualTheFilesAndTheSurfaceExportsByteForByte) {
  const auto [albedo_only, encoding] = GetParam();
  const Surface surface = ReconstructedSurface(albedo_only);
  ASSERT_EQ(surface.has_geometry, !albedo_only);
  io::WriteSurface(surface, tmp_ / "reconstruct");  // what textile-reconstruct writes
  FeatureStore::Open(tmp_ / "db")->Commit(Records(surface, encoding));
  const auto store = Reopen(tmp_ / "db");

  const fs::path files = tmp_ / "reconstruct";
  const auto png = [&](const char* name) {
    cv::Mat m = cv::imread((files / name).string(), cv::IMREAD_UNCHANGED);
    if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2RGBA);
    return m;
  };
  const auto albedo = store->GetMap("weave", "albedo");
  const auto normalmap = store->GetMap("weave", "normalmap");
  const auto mask = store->GetMap("weave", "mask");
  ASSERT_TRUE(albedo && normalmap && mask);
  EXPECT_TRUE(SamePixels(DecodeMap(*albedo), png("albedo.png")));
  EXPECT_TRUE(SamePixels(DecodeMap(*normalmap), png("normalmap.png")));
  EXPECT_TRUE(SamePixels(DecodeMap(*mask), png("mask.png")));

  // Every number of maps.json, exactly (JSON holds the float as a double, which reads back equal).
  const auto json = nlohmann::json::parse(testing::ReadFile(files / "maps.json"));
  const auto meta = store->GetSample("weave");
  EXPECT_EQ(json["id"], meta->id());
  EXPECT_EQ(json["has_geometry"], meta->has_geometry());
  EXPECT_EQ(json["width"], albedo->width());
  EXPECT_EQ(json["height"], albedo->height());
  EXPECT_EQ(json["albedo_scale"].get<double>(), albedo->albedo_scale());
  EXPECT_EQ(json["height_scale_px"].get<double>(), normalmap->height_scale());
  EXPECT_EQ(json["height_offset_px"].get<double>(), normalmap->height_offset());
  EXPECT_GT(albedo->albedo_scale(), 0.f);

  io::WriteSurface(LoadSurface(*store, "weave"), tmp_ / "export");
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(files)) {
    const fs::path exported = tmp_ / "export" / entry.path().filename();
    ASSERT_TRUE(fs::exists(exported)) << exported;
    EXPECT_EQ(testing::ReadFile(entry.path()), testing::ReadFile(exported))
        << entry.path().filename();
    ++compared;
  }
  EXPECT_EQ(compared, albedo_only ? 5 : 10);
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp_ / "export"), fs::directory_iterator()), compared);
}

INSTANTIATE_TEST_SUITE_P(GeometryAndEncodings, SurfaceRecords,
                         ::testing::Combine(::testing::Bool(),
                                            ::testing::Values(MapEncoding::kPng, MapEncoding::kRaw)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) ? "AlbedoOnly" : "Geometry") +
                                  (std::get<1>(info.param) == MapEncoding::kPng ? "Png" : "Raw");
                         });

TEST(SurfaceRecordsLoad, AStoreWithoutFloatMapsNamesWhatIsMissing) {
  textile::testing::TempDir tmp("surface_records_old");
  const Surface surface = ReconstructedSurface(false);
  FeatureStore::Open(tmp / "db")->Commit(Records(surface, MapEncoding::kPng, /*float_maps=*/false));
  const auto store = Reopen(tmp / "db");
  EXPECT_TRUE(store->GetMap("weave", "albedo"));
  try {
    LoadSurface(*store, "weave");
    FAIL() << "loaded a surface without float maps";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 'weave': the store holds no 'mask', "
                                         "'albedo_linear', 'normal', 'height' map records"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(LoadSurface(*store, "absent"), StoreError);
}

TEST(SurfaceRecordsDecode, AMapOfTheWrongShapeIsNamed) {
  const Surface surface = ReconstructedSurface(false);
  SampleRecords r = Records(surface, MapEncoding::kPng);
  for (auto& map : r.maps)
    if (map.kind() == "height") map = EncodeFloatMap(cv::Mat(8, 8, CV_32FC1, cv::Scalar(0)), "height");
  try {
    DecodeSurface(r.meta, r.maps);
    FAIL() << "decoded an 8 x 8 height map of a 40 x 40 sample";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("map 'height' is 8 x 8, the sample 40 x 40"), std::string::npos)
        << e.what();
  }
  r = Records(surface, MapEncoding::kPng);
  for (auto& map : r.maps)
    if (map.kind() == "normal") map = EncodeFloatMap(surface.height, "normal");  // 1 channel
  EXPECT_THROW(DecodeSurface(r.meta, r.maps), std::runtime_error);
  r.maps[0].set_albedo_scale(0);  // the albedo map of a store that predates albedo_scale
  EXPECT_THROW(DecodeSampleMap(r.meta, r.maps[0]), std::runtime_error);
}

}  // namespace
}  // namespace textile::store
