#include "query/tables/cluster_index.h"

#include <algorithm>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "query/tables/segment.h"
#include "tests/testing/snapshot_builder.h"

namespace textile::query {
namespace {

// The catalogue's segment with several clusters and blocks of at most 4 rows (BuildSegment).
const std::shared_ptr<const Segment>& TestSegment() {
  static const auto segment =
      testing::BuildSegment(textile::testing::ProceduralFeatureCatalogue(30, {0, 45, 160}));
  return segment;
}

TEST(ClusterIndex, BlocksPartitionEachCluster) {
  for (const auto& index : TestSegment()->indexes()) {
    ASSERT_GT(index->clusters(), 1);
    std::set<uint32_t> slots;
    uint32_t blocks = 0;
    for (int c = 0; c < index->clusters(); ++c) {
      ASSERT_LT(index->first_block(c), index->first_block(c + 1)) << "cluster " << c;
      EXPECT_EQ(index->block_begin(index->first_block(c)), index->begin(c));
      EXPECT_EQ(index->block_begin(index->first_block(c + 1)), index->end(c));
      for (uint32_t b = index->first_block(c); b < index->first_block(c + 1); ++b) {
        const uint32_t rows = index->block_begin(b + 1) - index->block_begin(b);
        EXPECT_GE(rows, 1u);
        EXPECT_LE(rows, 4u);
        ++blocks;
      }
      for (uint32_t p = index->begin(c); p < index->end(c); ++p) slots.insert(index->slot(p));
    }
    EXPECT_EQ(slots.size(), index->positions());  // every member once
    EXPECT_GT(blocks, uint32_t(index->clusters()));
  }
}

// Every row of a block is at least the block's (and its cluster's) box bound from the query,
// in P's space and so in the offset-invariant distance: queries are stored rows, rotated,
// perturbed and scaled copies of them, and vectors of noise.
TEST(ClusterIndex, BoxBoundsNeverExceedTheDistanceOfAMember) {
  const Segment& segment = *TestSegment();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  int single = 0, positive = 0, checked = 0;
  for (const auto& index : segment.indexes()) {
    if (index->terms().size() != 1) continue;
    ++single;
    const TableKey& key = index->terms()[0].key;
    const FeatureTable& table = *segment.table(key);
    const TableLayout& layout = table.layout();
    std::vector<std::vector<float>> queries;
    for (uint32_t r = 0; r < table.rows(); r += 17) {
      const auto row = table.row_values(r);
      std::vector<float> q(row.begin(), row.end()), scaled = q, noise(q.size());
      std::rotate(q.begin(), q.begin() + q.size() / 3, q.end());  // not a shift of an axis: any vector
      for (float& x : scaled) x = float(x * 1.5 + 0.01 * normal(rng));
      for (float& x : noise) x = float(normal(rng));
      queries.push_back(std::vector<float>(row.begin(), row.end()));
      queries.push_back(q);
      queries.push_back(scaled);
      queries.push_back(noise);
    }
    for (const auto& q : queries) {
      std::vector<float> embedding(layout.embedding_dims()), lb(layout.lb_dims());
      layout.Embed(q, embedding);
      layout.LowerBoundVector(q, embedding, lb);
      std::vector<float> projected(index->projection_dims(0));
      index->Project(0, lb, projected);
      double norm = 0;
      for (float x : q) norm += double(x) * x;
      const double slack = 1e-5 * (std::sqrt(norm) + table.max_norm());
      for (int c = 0; c < index->clusters(); ++c) {
        const double cluster_bound = index->ClusterBoxBound(0, c, projected);
        for (uint32_t b = index->first_block(c); b < index->first_block(c + 1); ++b) {
          const double bound = index->BlockBound(0, b, projected);
          EXPECT_LE(cluster_bound, bound + slack);
          positive += bound > 0;
          for (uint32_t p = index->block_begin(b); p < index->block_begin(b + 1); ++p) {
            const int32_t row = segment.row(key, index->slot(p));
            const double distance = layout.Distance(q, table.row_values(row)).distance;
            ASSERT_LE(bound, distance + slack) << key.ToString() << " block " << b;
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_GT(single, 3);
  EXPECT_GT(checked, 10000);
  EXPECT_GT(positive, checked / 10);  // the boxes bound, they are not all 0
}

}  // namespace
}  // namespace textile::query
