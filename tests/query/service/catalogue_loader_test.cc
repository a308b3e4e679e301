// The loader against a real RocksDB store: a full load, then catching up with a writer as a
// secondary instance (samples added, re-indexed, deleted), segments merged, answers unchanged.
#include "query/service/serving_catalogue.h"

#include <gtest/gtest.h>

#include "query/search/fusion.h"
#include "tests/testing/query_test_util.h"
#include "tests/testing/temp_dir.h"

namespace textile::query {
namespace {

using textile::testing::FeatureSample;
using textile::testing::TempDir;

const std::vector<FeatureSample>& Catalogue() {
  static const auto samples = textile::testing::ProceduralFeatureCatalogue(20, {0, 60, 130});
  return samples;
}

ServingOptions Options(const std::filesystem::path& db, int max_segments = 6) {
  ServingOptions options;
  options.db = db;
  options.catalogue.tables = {{"gabor", "normal"}, {"polarogram", "gradient"}, {"wedge", "albedo"}};
  options.catalogue.max_segments = max_segments;
  options.catalogue.segment.index.clusters = 4;
  return options;
}

std::shared_ptr<const Snapshot> Publish(ServingCatalogue& catalogue) {
  auto next = catalogue.Prepare();
  next->scales = ComputeScales(*next);
  catalogue.Publish(next);
  return next;
}

// Every query of every table, exact and brute force, against a snapshot built fresh.
void ExpectSameAnswers(const Snapshot& followed, const Snapshot& fresh,
                       const std::vector<FeatureSample>& queries) {
  ASSERT_EQ(followed.Samples(), fresh.Samples());
  for (const TableKey& key : Options("").catalogue.tables) {
    for (size_t q = 0; q < queries.size(); q += 5) {
      QueryVectors vectors;
      for (const auto& v : queries[q].vectors)
        if (features::ToString(v.method) == key.method && features::ToString(v.data) == key.data)
          vectors[key] = v.values;
      SearchSpec spec;
      spec.terms = {{key, 1, 1}};
      spec.k = 7;
      const auto a = Search(followed, spec, vectors);
      spec.mode = SearchMode::kBruteForce;
      const auto b = Search(fresh, spec, vectors);
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].id, b[i].id) << key.ToString();
        EXPECT_EQ(a[i].distance, b[i].distance) << key.ToString();
      }
    }
  }
}

TEST(CatalogueLoader, LoadsOnlyTheTablesAsked) {
  TempDir dir("query_loader_tables");
  testing::WriteStore(dir / "store", Catalogue());
  ServingCatalogue catalogue(Options(dir / "store"));
  const auto snapshot = Publish(catalogue);
  EXPECT_EQ(snapshot->Samples(), Catalogue().size());
  const auto rows = snapshot->TableRows();
  EXPECT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows.at({"gabor", "normal"}), Catalogue().size());
  EXPECT_GT(snapshot->scales.at({"gabor", "normal"}), 0);
}

TEST(CatalogueLoader, LoadsTheDefaultFusionsTransformedTables) {
  // No --tables: every stored table plus the transformed ones of the default fused rankings,
  // their rows = query::Apply of the stored vectors, their scales = query::DistanceScale; on a
  // full load and on rows added by a catch-up alike.
  TempDir dir("query_loader_transformed");
  const std::vector<FeatureSample> first(Catalogue().begin(), Catalogue().begin() + 40);
  testing::WriteStore(dir / "store", first);
  ServingOptions options = Options(dir / "store");
  options.catalogue.tables.clear();
  ServingCatalogue catalogue(options);
  Publish(catalogue);
  testing::WriteStore(dir / "store", {Catalogue().begin() + 40, Catalogue().end()});
  catalogue.CatchUp();
  const auto snapshot = Publish(catalogue);
  ASSERT_EQ(snapshot->segments.size(), 2u);
  const auto rows = snapshot->TableRows();
  EXPECT_EQ(rows.size(), 40u);  // 36 stored, 4 transformed for the defaults
  for (auto defaults : {DefaultAlbedoFusion(), DefaultPhotometricFusion()}) {
    for (const FusionEntry& e : defaults) {
      const TableKey key = KeyOf(e);
      ASSERT_EQ(rows.at(key), Catalogue().size()) << key.ToString();
      std::vector<features::FeatureVector> table;
      for (const FeatureSample& s : Catalogue()) {
        for (const auto& v : s.vectors) {
          if (v.method != e.method || v.data != e.data) continue;
          table.push_back(Apply(e.transform, v));
          table.back().id = s.id;
          const auto where = snapshot->Find(s.id);
          ASSERT_TRUE(where);
          const Segment& seg = *snapshot->segments[where->segment];
          const auto stored = seg.table(key)->row_values(seg.row(key, where->slot));
          ASSERT_TRUE(std::equal(stored.begin(), stored.end(), table.back().values.begin(),
                                 table.back().values.end()))
              << key.ToString() << " " << s.id;
        }
      }
      EXPECT_EQ(snapshot->scales.at(key), DistanceScale(table)) << key.ToString();
    }
  }
}

TEST(CatalogueLoader, FollowsAWriterAsASecondaryInstance) {
  TempDir dir("query_loader_follow");
  const std::vector<FeatureSample> first(Catalogue().begin(), Catalogue().begin() + 30);
  testing::WriteStore(dir / "store", first);
  // The writer keeps the store open (as a running textile-index does) while the service follows.
  auto writer = store::FeatureStore::Open(dir / "store");
  ServingCatalogue catalogue(Options(dir / "store", /*max_segments=*/2));
  auto before = Publish(catalogue);
  EXPECT_EQ(before->Samples(), 30u);

  // Added, re-indexed (with other vectors: another texture's), deleted.
  const std::vector<FeatureSample> added(Catalogue().begin() + 30, Catalogue().begin() + 45);
  textile::testing::CommitSamples(*writer, added);
  FeatureSample changed = Catalogue()[50];
  changed.id = first[4].id;
  changed.class_name = first[4].class_name;
  textile::testing::CommitSamples(*writer, {changed}, "second-job");
  writer->DeleteSample(first[9].id);
  EXPECT_EQ(catalogue.Current()->Samples(), 30u);  // nothing seen before catching up
  const uint64_t seq = catalogue.CatchUp();
  EXPECT_GT(seq, before->sequence);
  const auto after = Publish(catalogue);
  EXPECT_EQ(after->sequence, seq);
  EXPECT_EQ(after->Samples(), 44u);
  EXPECT_FALSE(after->Find(first[9].id));
  ASSERT_TRUE(after->Find(first[4].id));
  EXPECT_GT(after->segments.size(), 1u);
  EXPECT_LE(after->segments.size(), 2u);
  // The old snapshot, still held by a query, is unchanged.
  EXPECT_EQ(before->Samples(), 30u);
  EXPECT_TRUE(before->Find(first[9].id));

  // Three more small commits: segments stay at most 2 (merged), answers equal a fresh load.
  for (int i = 45; i < 54; i += 3) {
    textile::testing::CommitSamples(*writer, {Catalogue()[i], Catalogue()[i + 1], Catalogue()[i + 2]});
    catalogue.CatchUp();
    Publish(catalogue);
  }
  const auto followed = catalogue.Current();
  EXPECT_LE(followed->segments.size(), 2u);
  writer->Flush();
  ServingCatalogue fresh_catalogue(Options(dir / "store"));
  const auto fresh = Publish(fresh_catalogue);
  ExpectSameAnswers(*followed, *fresh, Catalogue());
  // The re-indexed sample answers with its new vectors.
  QueryVectors q;
  for (const auto& v : changed.vectors)
    if (v.method == features::Method::kGabor && v.data == features::DataType::kNormal)
      q[{"gabor", "normal"}] = v.values;
  SearchSpec spec;
  spec.terms = {{{"gabor", "normal"}, 1, 1}};
  spec.k = 2;
  const auto hits = Search(*followed, spec, q);
  EXPECT_TRUE(hits[0].id == first[4].id || hits[1].id == first[4].id);
}

TEST(CatalogueLoader, StartsOnAnEmptyStoreAndGrows) {
  TempDir dir("query_loader_empty");
  auto writer = store::FeatureStore::Open(dir / "store");
  ServingCatalogue catalogue(Options(dir / "store"));
  EXPECT_EQ(Publish(catalogue)->Samples(), 0u);
  textile::testing::CommitSamples(*writer, {Catalogue().begin(), Catalogue().begin() + 12});
  catalogue.CatchUp();
  const auto grown = Publish(catalogue);
  EXPECT_EQ(grown->Samples(), 12u);
  EXPECT_EQ(grown->TableRows().size(), 3u);
}

}  // namespace
}  // namespace textile::query
