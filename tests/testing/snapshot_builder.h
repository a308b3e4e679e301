#pragma once

#include <memory>
#include <vector>

#include "indexer/features/feature_vector.h"
#include "query/search/fusion.h"
#include "query/tables/snapshot.h"
#include "tests/testing/feature_catalogue.h"

namespace textile::query::testing {

// A one-segment snapshot of feature samples (no store), with index options small catalogues
// exercise (several clusters even for a few hundred rows, blocks of at most 4 rows). Like the loader, it adds the
// transformed tables of the default fused rankings (DefaultTables), their rows transformed.
inline std::shared_ptr<const Segment> BuildSegment(
    const std::vector<textile::testing::FeatureSample>& samples, int clusters = 8) {
  SegmentBuilder builder;
  std::map<TableKey, std::shared_ptr<const TableLayout>> layouts;
  for (const auto& sample : samples) {
    const uint32_t slot = builder.AddSample(sample.id, sample.class_name);
    for (const auto& v : sample.vectors) {
      const TableKey base{features::ToString(v.method), features::ToString(v.data)};
      for (const TableKey& key : DefaultTables({base})) {
        auto& layout = layouts[key];
        if (!layout) layout = std::make_shared<const TableLayout>(v, key.transform);
        std::vector<float> values = v.values;
        layout->ApplyTransform(values);
        builder.AddVector(slot, layout, values);
      }
    }
  }
  SegmentOptions options;
  options.index.clusters = clusters;
  options.index.projection_dims = 8;
  options.index.block_rows = 4;
  options.fused_indexes = DefaultFusionIndexes;
  return builder.Build(options);
}

inline std::shared_ptr<Snapshot> BuildSnapshot(
    const std::vector<textile::testing::FeatureSample>& samples, int clusters = 8) {
  auto snapshot = std::make_shared<Snapshot>();
  snapshot->segments.push_back(BuildSegment(samples, clusters));
  snapshot->hidden.push_back(nullptr);
  snapshot->scales = ComputeScales(*snapshot);
  return snapshot;
}

}  // namespace textile::query::testing
