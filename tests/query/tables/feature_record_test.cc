#include "query/tables/feature_record.h"

#include <cstring>

#include <gtest/gtest.h>

#include "indexer/features/feature_proto.h"

namespace textile::query {
namespace {

features::FeatureVector Combined(float base) {
  features::FeatureVector v;
  v.method = features::Method::kLeungMalik;
  v.data = features::DataType::kNormal;
  const features::OrientationAxis axis{6, 1, 30.0};
  v.parts = {{features::Method::kLeungMalik, 0, 12, axis},
             {features::Method::kLeungMalik, 12, 4, std::nullopt}};
  for (int i = 0; i < 16; ++i) v.values.push_back(base + 0.25f * i);
  return v;
}

std::string Record(const features::FeatureVector& v, const std::string& id) {
  return features::ToProto(v, id).SerializeAsString();
}

TEST(FeatureRecordReader, ReadsIdAndValuesOfRecordsWithTheReferenceLayout) {
  FeatureRecordReader reader(16);
  EXPECT_FALSE(reader.has_reference());
  float out[16];
  std::string_view id;
  const std::string first = Record(Combined(1), "s001");
  EXPECT_FALSE(reader.Read(first, &id, out)) << "no reference yet";
  reader.SetReference(first);
  ASSERT_TRUE(reader.has_reference());
  const features::FeatureVector other = Combined(-3.5f);
  const std::string record = Record(other, "sample_002");  // id views into it
  ASSERT_TRUE(reader.Read(record, &id, out));
  EXPECT_EQ(id, "sample_002");
  for (int i = 0; i < 16; ++i) EXPECT_EQ(out[i], other.values[i]);
}

TEST(FeatureRecordReader, LeavesOtherLayoutsAndEncodingsToTheFullParse) {
  FeatureRecordReader reader(16);
  reader.SetReference(Record(Combined(1), "a"));
  float out[16];
  std::string_view id;
  features::FeatureVector moved = Combined(1);  // same sizes, another axis
  moved.parts[0].axis->degrees_per_bin = 15;
  EXPECT_FALSE(reader.Read(Record(moved, "b"), &id, out));
  features::FeatureVector longer = Combined(1);
  longer.values.push_back(9);
  longer.parts[1].size = 5;
  EXPECT_FALSE(reader.Read(Record(longer, "c"), &id, out));
  const std::string good = Record(Combined(2), "d");
  EXPECT_FALSE(reader.Read(std::string_view(good).substr(0, good.size() - 3), &id, out))
      << "truncated";
  EXPECT_FALSE(FeatureRecordReader(15).Read(good, &id, out));
}

TEST(FeatureRecordReader, AcceptsUnpackedValues) {
  // The same vector with its values as one fixed32 field each (a valid encoding the parser
  // must accept as well): the layout fields, then tag 4 / wire type 5 per value.
  const features::FeatureVector v = Combined(0.5f);
  proto::FeatureVector p = features::ToProto(v, "u1");
  p.clear_values();
  std::string record = p.SerializeAsString();
  for (float x : v.values) {
    record.push_back(char((4 << 3) | 5));
    char bytes[4];
    std::memcpy(bytes, &x, 4);
    record.append(bytes, 4);
  }
  proto::FeatureVector parsed;
  ASSERT_TRUE(parsed.ParseFromString(record));
  ASSERT_EQ(parsed.values_size(), 16);
  FeatureRecordReader reader(16);
  reader.SetReference(Record(v, "ref"));
  float out[16];
  std::string_view id;
  ASSERT_TRUE(reader.Read(record, &id, out));
  EXPECT_EQ(id, "u1");
  for (int i = 0; i < 16; ++i) EXPECT_EQ(out[i], parsed.values(i));
}

}  // namespace
}  // namespace textile::query
