#include "query/search/searcher.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "indexer/features/distance.h"
#include "query/ranking/fusion_defaults.h"
#include "tests/testing/snapshot_builder.h"

namespace textile::query {
namespace {

using textile::testing::FeatureSample;

const std::vector<FeatureSample>& Catalogue() {
  // 40 textures x 4 rotations of real features, plus exact duplicates under other ids (ties).
  static const std::vector<FeatureSample> samples = [] {
    auto s = textile::testing::ProceduralFeatureCatalogue(40, {0, 30, 75, 140});
    for (int i = 0; i < 12; ++i) {
      FeatureSample copy = s[i * 7];
      copy.id = "dup_" + copy.id;
      s.push_back(copy);
    }
    return s;
  }();
  return samples;
}

const std::shared_ptr<Snapshot>& CatalogueSnapshot() {
  static const std::shared_ptr<Snapshot> snapshot = testing::BuildSnapshot(Catalogue());
  return snapshot;
}

// The sample's vector of a table, through the table's transform (query::Apply, the study's).
features::FeatureVector VectorOf(const FeatureSample& s, const TableKey& key) {
  for (const auto& v : s.vectors)
    if (features::ToString(v.method) == key.method && features::ToString(v.data) == key.data)
      return Apply(key.transform, v);
  throw std::runtime_error("no " + key.ToString());
}

QueryVectors QueryOf(const FeatureSample& s, const std::vector<SearchTerm>& terms) {
  QueryVectors q;
  for (const auto& t : terms) q[t.key] = VectorOf(s, t.key).values;
  return q;
}

// The definition, independent of the service's code: every sample, the features library's
// distance on FeatureVector objects, sorted by (distance, id).
std::vector<std::pair<double, std::string>> Definition(const QueryVectors& q,
                                                       const std::vector<SearchTerm>& terms,
                                                       int k) {
  std::vector<std::pair<double, std::string>> all;
  for (const auto& s : Catalogue()) {
    double d = 0;
    for (const auto& t : terms) {
      features::FeatureVector a = VectorOf(s, t.key);
      a.values = q.at(t.key);
      d += t.weight / t.scale * features::OffsetInvariantDistance(a, VectorOf(s, t.key)).distance;
    }
    all.emplace_back(d, s.id);
  }
  std::sort(all.begin(), all.end());
  all.resize(std::min<size_t>(k, all.size()));
  return all;
}

SearchSpec Spec(std::vector<SearchTerm> terms, int k) {
  SearchSpec spec;
  spec.terms = std::move(terms);
  spec.k = k;
  return spec;
}

void ExpectSame(const std::vector<Hit>& a, const std::vector<Hit>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id) << "rank " << i;
    EXPECT_EQ(a[i].distance, b[i].distance) << "rank " << i;  // bit for bit
    EXPECT_EQ(a[i].rotation_deg, b[i].rotation_deg) << "rank " << i;
  }
}

class SingleTable : public ::testing::TestWithParam<std::string> {};

TEST_P(SingleTable, ExactEqualsBruteForceAndTheDefinition) {
  const auto& snapshot = CatalogueSnapshot();
  const std::vector<SearchTerm> terms = {{ParseTableKey(GetParam()), 1, 1}};
  std::mt19937 rng(3);
  int pruned_queries = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const FeatureSample& s = Catalogue()[rng() % Catalogue().size()];
    QueryVectors q = QueryOf(s, terms);
    if (trial % 2) {  // a perturbed query, not a stored vector
      std::normal_distribution<float> noise(0, 0.05f);
      for (float& v : q.begin()->second) v += noise(rng);
    }
    for (int k : {1, 5, 10, 200}) {
      SearchSpec spec = Spec(terms, k);
      SearchCounters exact_counters;
      const auto exact = Search(*snapshot, spec, q, nullptr, &exact_counters);
      spec.mode = SearchMode::kBruteForce;
      const auto brute = Search(*snapshot, spec, q);
      ExpectSame(exact, brute);
      const auto definition = Definition(q, terms, k);
      ASSERT_EQ(definition.size(), brute.size());
      for (size_t i = 0; i < brute.size(); ++i) {
        EXPECT_EQ(brute[i].id, definition[i].second);
        EXPECT_EQ(brute[i].distance, definition[i].first);
      }
      if (k == 5 && exact_counters.refined < int64_t(Catalogue().size())) ++pruned_queries;
    }
  }
  // The index must prune on real vectors (not just fall back to a scan).
  EXPECT_GT(pruned_queries, 10) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Tables, SingleTable,
                         ::testing::Values("gabor/normal", "polarogram/gradient", "wedge/albedo",
                                           "combined/albedo", "leung_malik/normal",
                                           "histogram/albedo", "ring/gradient",
                                           "histogram/albedo~sqrt", "schmid/normal~centred"),
                         [](const auto& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '/', '_');
                           std::replace(name.begin(), name.end(), '~', '_');
                           return name;
                         });

TEST(Search, TiesAreOrderedById) {
  const auto& snapshot = CatalogueSnapshot();
  const std::vector<SearchTerm> terms = {{{"gabor", "albedo"}, 1, 1}};
  const FeatureSample& s = Catalogue()[7];  // has a duplicate "dup_t001_r3"
  const auto hits = Search(*snapshot, Spec(terms, 2), QueryOf(s, terms));
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].distance, hits[1].distance);
  EXPECT_EQ(hits[0].id, "dup_" + s.id);  // "d" < "t"
  EXPECT_EQ(hits[1].id, s.id);
}

TEST(Search, FusedExactEqualsBruteForce) {
  const auto& snapshot = CatalogueSnapshot();
  std::vector<SearchTerm> terms;
  for (const char* key : {"gabor/normal", "histogram/albedo", "polarogram/gradient"}) {
    const TableKey k = ParseTableKey(key);
    terms.push_back({k, 1.0, snapshot->scales.at(k)});
  }
  terms[1].weight = 0.5;
  std::mt19937 rng(5);
  for (int trial = 0; trial < 15; ++trial) {
    const FeatureSample& s = Catalogue()[rng() % Catalogue().size()];
    const QueryVectors q = QueryOf(s, terms);
    SearchSpec spec = Spec(terms, 10);
    const auto exact = Search(*snapshot, spec, q);
    spec.mode = SearchMode::kBruteForce;
    const auto brute = Search(*snapshot, spec, q);
    ExpectSame(exact, brute);
    const auto definition = Definition(q, terms, 10);
    for (size_t i = 0; i < brute.size(); ++i) EXPECT_EQ(brute[i].id, definition[i].second);
    ASSERT_EQ(exact[0].terms.size(), 3u);
    // Per-method distances are the single-table distances.
    const auto single = Search(*snapshot, Spec({{terms[0].key, 1, 1}}, 200), q);
    const auto it = std::find_if(single.begin(), single.end(),
                                 [&](const Hit& h) { return h.id == exact[0].id; });
    ASSERT_NE(it, single.end());
    EXPECT_EQ(exact[0].terms[0].distance, it->distance);
  }
}

// The default fused rankings (query/fusion_defaults.h) as the service runs them: transformed
// tables, scales of the snapshot, exact = brute force = the study's definition
// (query::FusedDistance with query::DistanceScale over the transformed FeatureVectors).
TEST(Search, DefaultFusionsEqualTheStudysDefinition) {
  const auto& snapshot = CatalogueSnapshot();
  for (auto defaults : {DefaultAlbedoFusion(), DefaultPhotometricFusion()}) {
    std::vector<SearchTerm> terms;
    std::vector<double> scales;
    for (const FusionEntry& e : defaults) {
      const TableKey key = KeyOf(e);
      std::vector<features::FeatureVector> table;
      for (const auto& s : Catalogue()) {
        table.push_back(VectorOf(s, key));
        table.back().id = s.id;  // DistanceScale orders by id
      }
      const double scale = DistanceScale(table);
      EXPECT_EQ(snapshot->scales.at(key), scale) << key.ToString();
      terms.push_back({key, e.weight, snapshot->scales.at(key)});
      scales.push_back(scale);
    }
    std::mt19937 rng(11);
    for (int trial = 0; trial < 8; ++trial) {
      const FeatureSample& s = Catalogue()[rng() % Catalogue().size()];
      QueryVectors q = QueryOf(s, terms);
      if (trial % 2) {
        std::normal_distribution<float> noise(0, 0.02f);
        for (auto& [key, values] : q)
          for (float& v : values) v += noise(rng);
      }
      SearchSpec spec = Spec(terms, 12);
      SearchCounters counters;
      const auto exact = Search(*snapshot, spec, q, nullptr, &counters);
      EXPECT_LT(counters.refined, int64_t(Catalogue().size()));  // the fused index prunes
      spec.mode = SearchMode::kBruteForce;
      ExpectSame(exact, Search(*snapshot, spec, q));
      std::vector<std::pair<double, std::string>> all;
      for (const auto& other : Catalogue()) {
        std::vector<double> d;
        for (const SearchTerm& t : terms) {
          features::FeatureVector a = VectorOf(other, t.key);
          a.values = q.at(t.key);
          d.push_back(features::OffsetInvariantDistance(a, VectorOf(other, t.key)).distance);
        }
        all.emplace_back(FusedDistance(defaults, d, scales), other.id);
      }
      std::sort(all.begin(), all.end());
      for (size_t i = 0; i < exact.size(); ++i) {
        EXPECT_EQ(exact[i].id, all[i].second) << "rank " << i;
        EXPECT_NEAR(exact[i].distance, all[i].first, 1e-9 * (1 + all[i].first));
      }
      // rotation_deg of the plain-image default: its gabor/albedo term's best offset.
      if (defaults.data() == DefaultAlbedoFusion().data()) {
        for (const Hit& h : exact) EXPECT_EQ(h.rotation_deg, h.terms[0].rotation_deg);
      }
    }
  }
}

TEST(Search, RotationFromGaborWhenNoTermIsDirectional) {
  const auto& snapshot = CatalogueSnapshot();
  const auto rotated = textile::testing::ProceduralFeatureCatalogue(40, {0, 30, 75, 140});
  std::vector<SearchTerm> terms;
  for (const FusionEntry& e : DefaultPhotometricFusion())
    terms.push_back({KeyOf(e), e.weight, snapshot->scales.at(KeyOf(e))});
  const TableKey gabor{"gabor", "albedo"};
  int turned = 0;
  for (int t = 0; t < 40; ++t) {
    const FeatureSample& query = rotated[t * 4 + 1];  // 30 deg
    SearchSpec spec = Spec(terms, 3);
    spec.rotation = gabor;
    QueryVectors q = QueryOf(query, terms);
    q[gabor] = VectorOf(query, gabor).values;
    for (const Hit& h : Search(*snapshot, spec, q)) {
      const auto stored = std::find_if(Catalogue().begin(), Catalogue().end(),
                                       [&](const FeatureSample& c) { return c.id == h.id; });
      features::FeatureVector a = VectorOf(query, gabor);
      EXPECT_EQ(h.rotation_deg,
                features::OffsetInvariantDistance(a, VectorOf(*stored, gabor)).rotation_deg);
      turned += h.id == rotated[t * 4].id && h.rotation_deg == 30;
    }
  }
  EXPECT_GE(turned, 20);
}

TEST(Search, FiltersAndExcludeSelf) {
  const auto& snapshot = CatalogueSnapshot();
  const std::vector<SearchTerm> terms = {{{"gabor", "normal"}, 1, 1}};
  const FeatureSample& s = Catalogue()[13];
  SearchSpec spec = Spec(terms, 5);
  spec.exclude_id = s.id;
  for (const auto& h : Search(*snapshot, spec, QueryOf(s, terms))) EXPECT_NE(h.id, s.id);
  spec.class_name = "c002";  // no duplicate of texture 2
  auto hits = Search(*snapshot, spec, QueryOf(s, terms));
  EXPECT_EQ(hits.size(), 4u);
  for (const auto& h : hits) EXPECT_EQ(h.class_name, "c002");
  // Fewer matches than k: every cluster is entered with no k-th distance (its opening rows
  // ranked first, the rest with no limit), and still the brute-force answer.
  spec.mode = SearchMode::kBruteForce;
  ExpectSame(Search(*snapshot, spec, QueryOf(s, terms)), hits);
  spec.mode = SearchMode::kExact;
  spec.class_name = "";
  spec.id_prefix = "dup_";
  hits = Search(*snapshot, spec, QueryOf(s, terms));
  EXPECT_EQ(hits.size(), 5u);
  for (const auto& h : hits) EXPECT_EQ(h.id.rfind("dup_", 0), 0u);
  spec.mode = SearchMode::kBruteForce;
  ExpectSame(Search(*snapshot, spec, QueryOf(s, terms)), hits);
}

TEST(Search, RotatedQueryFindsItsTextureAndAngle) {
  // The same texture rendered 30 deg further: the best Gabor offset is one 30 deg bin.
  const auto& snapshot = CatalogueSnapshot();
  const auto rotated = textile::testing::ProceduralFeatureCatalogue(40, {0, 30, 75, 140});
  const std::vector<SearchTerm> terms = {{{"gabor", "normal"}, 1, 1}};
  int right = 0, turned = 0;
  for (int t = 0; t < 40; ++t) {
    SearchSpec spec = Spec(terms, 1);
    spec.exclude_id = rotated[t * 4 + 1].id;
    const auto hits = Search(*snapshot, spec, QueryOf(rotated[t * 4 + 1], terms));
    right += hits[0].class_name == rotated[t * 4 + 1].class_name;
    turned += hits[0].id == rotated[t * 4].id && hits[0].rotation_deg == 30;
  }
  EXPECT_GE(right, 36);
  EXPECT_GE(turned, 20);
}

TEST(Search, RandomVectorsWithManySegmentsAndHiddenRows) {
  // Uniform random vectors (no structure to prune with) over three segments, some rows hidden.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0, 1);
  const auto& base = Catalogue()[0];
  std::vector<std::vector<FeatureSample>> parts(3);
  for (int i = 0; i < 300; ++i) {
    FeatureSample s;
    s.id = "r" + std::to_string(i);
    s.class_name = "k" + std::to_string(i % 5);
    for (const auto& v : base.vectors) {
      if (v.method != features::Method::kPolarogram && v.method != features::Method::kWedge) continue;
      features::FeatureVector r = v;
      for (float& x : r.values) x = u(rng);
      s.vectors.push_back(r);
    }
    parts[i % 3].push_back(s);
  }
  auto snapshot = std::make_shared<Snapshot>();
  for (const auto& p : parts) {
    snapshot->segments.push_back(testing::BuildSegment(p, 5));
    auto hidden = std::make_shared<std::vector<bool>>(p.size());
    for (size_t i = 0; i < p.size(); i += 7) (*hidden)[i] = true;
    snapshot->hidden.push_back(hidden);
  }
  for (const char* key : {"wedge/normal", "polarogram/albedo"}) {
    const std::vector<SearchTerm> terms = {{ParseTableKey(key), 1, 1}};
    for (int trial = 0; trial < 10; ++trial) {
      QueryVectors q;
      q[terms[0].key] = VectorOf(parts[trial % 3][trial], terms[0].key).values;
      SearchSpec spec = Spec(terms, 7);
      const auto exact = Search(*snapshot, spec, q);
      spec.mode = SearchMode::kBruteForce;
      const auto brute = Search(*snapshot, spec, q);
      ExpectSame(exact, brute);
      for (const auto& h : exact) {
        const int i = std::stoi(h.id.substr(1));
        EXPECT_NE((i / 3) % 7, 0) << "hidden row " << h.id << " returned";
      }
    }
  }
}

TEST(Search, ApproximateReturnsExactDistancesOfItsCandidates) {
  const auto& snapshot = CatalogueSnapshot();
  const std::vector<SearchTerm> terms = {{{"polarogram", "gradient"}, 1, 1}};
  int found = 0, total = 0;
  for (int i = 0; i < 40; ++i) {
    const QueryVectors q = QueryOf(Catalogue()[i * 4], terms);
    SearchSpec spec = Spec(terms, 10);
    const auto exact = Search(*snapshot, spec, q);
    spec.mode = SearchMode::kApproximate;
    const auto approx = Search(*snapshot, spec, q);
    ASSERT_EQ(approx.size(), 10u);
    for (size_t r = 0; r + 1 < approx.size(); ++r) EXPECT_LE(approx[r].distance, approx[r + 1].distance);
    for (const auto& h : approx) {
      const auto it = std::find_if(exact.begin(), exact.end(), [&](const Hit& e) { return e.id == h.id; });
      found += it != exact.end();
      if (it != exact.end()) {
        EXPECT_EQ(it->distance, h.distance);
      }
    }
    total += 10;
  }
  EXPECT_GT(found, total / 2);  // recall well above chance
}

TEST(Search, RejectsBadQueries) {
  const auto& snapshot = CatalogueSnapshot();
  const std::vector<SearchTerm> terms = {{{"gabor", "normal"}, 1, 1}};
  QueryVectors q = QueryOf(Catalogue()[0], terms);
  EXPECT_THROW(Search(*snapshot, Spec(terms, 0), q), std::invalid_argument);
  EXPECT_THROW(Search(*snapshot, Spec({{{"gabor", "nope"}, 1, 1}}, 3), q), std::invalid_argument);
  q.begin()->second.pop_back();
  EXPECT_THROW(Search(*snapshot, Spec(terms, 3), q), std::invalid_argument);
  q = QueryOf(Catalogue()[0], terms);
  q.begin()->second[3] = NAN;
  EXPECT_THROW(Search(*snapshot, Spec(terms, 3), q), std::invalid_argument);
}

TEST(Search, StopsWhenCancelled) {
  const auto& snapshot = CatalogueSnapshot();
  const std::vector<SearchTerm> terms = {{{"gabor", "normal"}, 1, 1}};
  StopToken stop;
  stop.Cancel();
  EXPECT_THROW(Search(*snapshot, Spec(terms, 3), QueryOf(Catalogue()[0], terms), &stop), SearchStopped);
  StopToken late;
  late.SetDeadline(std::chrono::steady_clock::now() - std::chrono::seconds(1));
  try {
    Search(*snapshot, Spec(terms, 3), QueryOf(Catalogue()[0], terms), &late);
    FAIL();
  } catch (const SearchStopped& e) {
    EXPECT_TRUE(e.deadline());
  }
}

}  // namespace
}  // namespace textile::query
