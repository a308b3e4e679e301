#include "indexer/features/feature_vector.h"

#include <cmath>

#include <gtest/gtest.h>

#include "indexer/features/distance.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/features/feature_json.h"
#include "indexer/features/filter_set.h"
#include "indexer/features/method_registry.h"
#include "tests/testing/procedural_texture.h"

namespace textile::features {
namespace {

TEST(FeatureVector, NamesRoundTrip) {
  for (Method m : kAllMethods) EXPECT_EQ(ParseMethod(ToString(m)), m);
  for (DataType d : kAllDataTypes) EXPECT_EQ(ParseDataType(ToString(d)), d);
  EXPECT_EQ(ToString(Method::kLeungMalik), "leung_malik");
  EXPECT_THROW(ParseMethod("gabbor"), std::invalid_argument);
  EXPECT_THROW(ParseDataType("bump"), std::invalid_argument);
  try {
    ParseMethod("gabbor");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gabbor' (known: histogram, ring, wedge, gabor, schmid, "
                                         "leung_malik, mr8, mr4, polarogram, combined, lbp, clbp)"),
              std::string::npos)
        << e.what();
  }
}

// Vector lengths do not depend on the image size; 96 x 96 keeps each test process short.
const std::vector<FeatureVector>& Full() {
  static const auto v = FeatureExtractor().Extract(testing::RenderTexture(testing::RandomTexture(3), 96, 96, 0, "s"));
  return v;
}

TEST(FeatureVector, ThesisLengthsAndEightKilobyteLimit) {
  const std::map<Method, int> per_channel = {
      {Method::kHistogram, 0}, {Method::kRing, 20},   {Method::kWedge, 20},
      {Method::kGabor, 30},    {Method::kSchmid, 13}, {Method::kLeungMalik, 48},
      {Method::kMr8, 8},       {Method::kMr4, 4},     {Method::kPolarogram, 360}};
  const auto& all = Full();
  ASSERT_EQ(all.size(), 36u);
  for (const FeatureVector& fv : all) {
    EXPECT_LE(fv.values.size() * sizeof(float), kMaxVectorBytes) << ToString(fv.method);
    if (fv.method == Method::kCombined) {
      int expected = 512;
      for (const auto& [m, n] : per_channel) expected += n * NumChannels(fv.data);
      EXPECT_EQ(int(fv.values.size()), expected);
    } else if (fv.method == Method::kHistogram) {
      EXPECT_EQ(fv.values.size(), 512u);
    } else if (fv.method == Method::kLbp) {
      EXPECT_EQ(fv.values.size(), 10u + 18u + 26u);  // P + 2 per (P, R), one grey channel
    } else if (fv.method == Method::kClbp) {
      EXPECT_EQ(fv.values.size(), 3u * (10u + 18u + 26u));
    } else {
      EXPECT_EQ(int(fv.values.size()), per_channel.at(fv.method) * NumChannels(fv.data));
    }
    EXPECT_EQ(fv.raw.size(), fv.values.size());
    int covered = 0;
    for (const Part& p : fv.parts) {
      EXPECT_EQ(p.offset, covered);
      covered += p.size;
    }
    EXPECT_EQ(covered, int(fv.values.size()));
  }
}

// The registry is what the extractor does: sizes, parts and axes of every extracted vector, and
// the filter set's banks, follow its entries.
TEST(MethodRegistry, DescribesTheExtractedVectorsAndBanks) {
  const std::shared_ptr<const FilterSet> set = GetFilterSet(96, 96);
  int owned = 0;
  for (const MethodSpec& spec : kMethodRegistry) {
    EXPECT_EQ(ToString(spec.method), spec.name);
    if (spec.source != MethodSource::kFilterBank) {
      EXPECT_EQ(set->Offset(spec.method), -1) << spec.name;
      continue;
    }
    EXPECT_EQ(set->Count(spec.method), int(Spec(spec.bank).filters().size())) << spec.name;
    EXPECT_EQ(set->Offset(spec.method), set->Offset(spec.bank)) << spec.name;
    if (spec.owns_filters()) owned += set->Count(spec.method);
  }
  EXPECT_EQ(owned, set->num_filters());
  for (const FeatureVector& fv : Full()) {
    const MethodSpec& spec = Spec(fv.method);
    EXPECT_EQ(int(fv.values.size()), VectorSize(fv.method, NumChannels(fv.data))) << spec.name;
    if (spec.source == MethodSource::kFilterBank || spec.source == MethodSource::kPolarogram) {
      ASSERT_EQ(int(fv.parts.size()), spec.num_parts) << spec.name;
      for (int p = 0; p < spec.num_parts; ++p) {
        EXPECT_EQ(fv.parts[p].size, spec.parts[p].per_channel * NumChannels(fv.data));
        EXPECT_EQ(fv.parts[p].axis, spec.parts[p].axis) << spec.name;
      }
      EXPECT_EQ(fv.axis, spec.axis()) << spec.name;
    }
  }
}

TEST(FeatureVector, HistogramsSumToOne) {
  for (const FeatureVector& fv : Full()) {
    if (fv.method != Method::kHistogram) continue;
    double sum = 0;
    for (float v : fv.values) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
}

TEST(FeatureJson, RoundTripKeepsValuesAxesAndDistance) {
  for (const FeatureVector& fv : Full()) {
    const nlohmann::json j = nlohmann::json::parse(ToJson(fv, true).dump());
    const FeatureVector back = FromJson(j);
    EXPECT_EQ(back.values, fv.values);
    EXPECT_EQ(back.parts, fv.parts);
    EXPECT_EQ(back.axis, fv.axis);
    EXPECT_EQ(back.raw.size(), fv.raw.size());
    EXPECT_EQ(j.contains("parts"), fv.parts.size() > 1);
    EXPECT_EQ(EuclideanDistance(back, fv), 0);
    EXPECT_LT(OffsetInvariantDistance(back, fv).distance, 1e-5);  // FFT form: rounding only
  }
}

TEST(FeatureJson, DirectionalMethodsCarryTheirAxis) {
  for (const FeatureVector& fv : Full()) {
    const nlohmann::json j = ToJson(fv);
    if (fv.method == Method::kWedge) {
      EXPECT_EQ(j["orientation_axis"]["length"], 20);
      EXPECT_EQ(j["orientation_axis"]["degrees_per_bin"], 9.0);
    } else if (fv.method == Method::kRing || fv.method == Method::kHistogram) {
      EXPECT_TRUE(j["orientation_axis"].is_null());
    } else if (fv.method == Method::kLeungMalik) {
      EXPECT_EQ(j["parts"].size(), 2u);
      EXPECT_EQ(j["parts"][0]["orientation_axis"]["length"], 6);
      EXPECT_TRUE(j["parts"][1]["orientation_axis"].is_null());
    }
  }
}

// Numbers are taken as written: a fraction, a string or an out-of-range value where an integer
// belongs is refused (nlohmann's get<int> would truncate 20.5 to 20), as is trailing garbage.
TEST(FeatureJson, RefusesNumbersThatAreNotExactlyIntegers) {
  nlohmann::json j;
  for (const FeatureVector& fv : Full())
    if (fv.method == Method::kWedge) j = ToJson(fv);
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(FromJson(j).axis->length, 20);
  for (const nlohmann::json& bad : {nlohmann::json(20.5), nlohmann::json("20"),
                                    nlohmann::json(10000000000LL), nlohmann::json(nullptr)}) {
    nlohmann::json k = j;
    k["orientation_axis"]["length"] = bad;
    EXPECT_THROW(FromJson(k), std::exception) << bad.dump();
  }
  nlohmann::json k = j;
  k["orientation_axis"]["degrees_per_bin"] = "9";
  EXPECT_THROW(FromJson(k), std::invalid_argument);
  std::string text = j.dump();
  const size_t at = text.find("\"length\":20");
  ASSERT_NE(at, std::string::npos) << text;
  text.insert(at + 11, "x");  // "length":20x
  EXPECT_THROW(FromJson(nlohmann::json::parse(text)), nlohmann::json::parse_error);
}

// Vector elements too: a boolean, a string or a number beyond float range is refused, not read
// as 1, parsed or turned into inf.
TEST(FeatureJson, RefusesVectorElementsThatAreNotFiniteNumbers) {
  const nlohmann::json j = ToJson(Full()[0], /*with_raw=*/true);
  EXPECT_EQ(FromJson(j).values, Full()[0].values);
  for (const char* key : {"vector", "raw"})
    for (const nlohmann::json& bad :
         {nlohmann::json(true), nlohmann::json("0.5"), nlohmann::json(nullptr)}) {
      nlohmann::json k = j;
      k[key][1] = bad;
      EXPECT_THROW(FromJson(k), std::invalid_argument) << key << " " << bad.dump();
    }
  nlohmann::json k = j;
  k["vector"][1] = 1e300;  // a float vector: out of range
  EXPECT_THROW(FromJson(k), std::invalid_argument);
  k = j;
  k["raw"][1] = 1e300;  // raw energies are doubles
  EXPECT_EQ(FromJson(k).raw[1], 1e300);
}

TEST(FeatureJson, RejectsPartsOutsideTheVector) {
  nlohmann::json j = ToJson(Full()[0]);
  j["parts"] = {
      {{"method", "ring"}, {"offset", 500}, {"size", 100}, {"orientation_axis", nullptr}}};
  EXPECT_THROW(FromJson(j), std::invalid_argument);
}

}  // namespace
}  // namespace textile::features

namespace textile::features {
namespace {

// The recipe of docs/formats.md, written against the JSON alone (no library types): parts, the
// element index offset + b*n*s + k*s + j, and a shift m taking bin k to (k + m) mod n in every
// block.
double JsonRecipeDistance(const nlohmann::json& a, const nlohmann::json& b, double* rotation) {
  nlohmann::json parts =
      a.contains("parts") ? a["parts"]
                          : nlohmann::json::array({{{"offset", 0},
                                                    {"size", a["vector"].size()},
                                                    {"orientation_axis", a["orientation_axis"]}}});
  double total = 0;
  *rotation = 0;
  bool have_rotation = false;
  for (const auto& part : parts) {
    const int offset = part["offset"], size = part["size"];
    const auto& axis = part["orientation_axis"];
    auto at = [](const nlohmann::json& v, int i) { return v["vector"][i].get<double>(); };
    if (axis.is_null()) {
      for (int i = offset; i < offset + size; ++i) total += std::pow(at(a, i) - at(b, i), 2);
      continue;
    }
    const int n = axis["length"], s = axis["stride"];
    const double d = axis["degrees_per_bin"];
    double best = INFINITY;
    int best_m = 0;
    for (int m = 0; m < n; ++m) {
      double sum = 0;
      for (int blk = 0; blk < size / (n * s); ++blk)
        for (int k = 0; k < n; ++k)
          for (int j = 0; j < s; ++j)
            sum += std::pow(at(a, offset + blk * n * s + k * s + j) -
                                at(b, offset + blk * n * s + ((k - m + n) % n) * s + j),
                            2);
      if (sum < best) {
        best = sum;
        best_m = m;
      }
    }
    total += best;
    const bool lead = a["method"] != "combined" || part["method"] == "wedge";
    if (lead && !have_rotation) {
      double deg = best_m * d;
      if (deg > n * d / 2) deg -= n * d;
      *rotation = deg;
      have_rotation = true;
    }
  }
  return std::sqrt(total);
}

TEST(FeatureJson, JsonRecipeReproducesTheLibraryDistance) {
  const FeatureExtractor extractor;
  const testing::ProceduralTexture tex = testing::RandomTexture(8);
  const auto a = extractor.Extract(testing::RenderTexture(tex, 96, 96, 41, "a"));
  const auto b = extractor.Extract(testing::RenderTexture(tex, 96, 96, 0, "b"));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    double rotation = 0;
    const double d = JsonRecipeDistance(ToJson(a[i]), ToJson(b[i]), &rotation);
    const DistanceResult r = OffsetInvariantDistance(a[i], b[i]);
    EXPECT_NEAR(d, r.distance, 1e-5 * (1 + d))
        << ToString(a[i].data) << "/" << ToString(a[i].method);
    EXPECT_DOUBLE_EQ(rotation, r.rotation_deg)
        << ToString(a[i].data) << "/" << ToString(a[i].method);
  }
}

}  // namespace
}  // namespace textile::features
