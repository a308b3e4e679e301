#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "proto/textile/v1/query.pb.h"
#include "query/search/fusion.h"
#include "query/search/query_featurizer.h"
#include "query/search/search_error.h"
#include "query/search/searcher.h"

namespace textile::query {

// A loaded table as the service reports it (ListMethods, Stats).
struct TableInfo {
  int64_t rows = 0;
  int dims = 0;
  bool directional = false;
  int64_t bytes = 0;
};

// What the service knows about the catalogue it serves (over all MPI ranks), refreshed with
// every snapshot.
struct CatalogueInfo {
  std::map<TableKey, TableInfo> tables;
  std::map<TableKey, double> scales;
  std::shared_ptr<const CatalogueRanking> ranking;  // Snapshot::ranking
  uint64_t sequence = 0;
  int64_t samples = 0;
  int segments = 0;
  int ranks = 1;
  double load_s = 0;
  int64_t resident_bytes = 0;  // summed over ranks
  int64_t memory_bytes = 0;    // the snapshots' tables and indexes
  int64_t last_catch_up_unix_ms = 0;
  int64_t catch_ups = 0;  // since the process started
};

struct RequestLimits {
  int max_k = 100000;
  size_t max_name = 1024;  // ids, class names, prefixes
  // Pixels an upload may decode to, its images and mask together (96 DiLiGenT images of
  // 612 x 512 fit): about 16 bytes each while it is featurised.
  uint64_t max_upload_pixels = uint64_t(32) << 20;
  // Zooms an uploaded query is searched at when its request's `scales` is 0 (ScalePyramid).
  int default_scales = 3;
};

// A validated SearchRequest. Its vectors are known for uploads; a stored sample's are looked up
// where the sample lives (ResolveStoredQuery, or its MPI shard) before FinishPlan.
struct SearchPlan {
  SearchSpec spec;  // terms carry the weights; the engine sets the scales of its snapshot
  bool fused = false;
  bool default_fusion = false;  // terms chosen by FinishPlan (DefaultFusion of the data types)
  std::vector<TableKey> catalogue;  // the tables loaded (CatalogueInfo), for the default
  std::string sample_id;
  QueryVectors vectors;
  std::string query_id;
  double zoom = 1;  // the resampling of the upload its vectors were featurised at
};

// Throws SearchError: kInvalidArgument (naming the valid method or data names, or the loaded
// tables) for anything malformed, kResourceExhausted for k or an upload's pixels beyond the
// limits; featurises uploaded images and captures (their bad input is kInvalidArgument naming the
// query).
void PlanSearch(const v1::SearchRequest& request, const CatalogueInfo& info,
                const QueryFeaturizer& featurizer, const RequestLimits& limits, SearchPlan* plan);
// The query zooms of an n-scale pyramid, 2^(j/4) for j = -(n-1)/2 .. (n-1)/2, 1 first, then
// the others in increasing order; n is 1, 3 or 5 (std::invalid_argument otherwise).
std::vector<double> ScalePyramid(int n);
// The searches a request runs: PlanSearch's, and for an uploaded image or capture one more per
// zoom of the pyramid (request.scales, or limits.default_scales when 0), each featurised from
// the upload resampled by its zoom; plans->front() is the unzoomed one. The answer to the
// request is the k least of their matches, each id at its least distance (AnswerSearch): exact
// top k under the least-over-zooms distance, since an id among those k is among the k of the
// zoom that attains its distance. Throws SearchError as PlanSearch, kInvalidArgument naming
// `scales` for any other count.
void PlanSearches(const v1::SearchRequest& request, const CatalogueInfo& info,
                  const QueryFeaturizer& featurizer, const RequestLimits& limits,
                  std::vector<SearchPlan>* plans);
// A stored sample's vectors from a snapshot; throws SampleNotFound when it is not there.
void ResolveStoredQuery(const Snapshot& snapshot, SearchPlan* plan);
// kNotFound: "sample 'ID' is not in the catalogue".
SearchError SampleNotFound(const std::string& id);
// Once the vectors are known: a default fused ranking becomes DefaultFusion of the data types
// both the query and the catalogue have; a transformed term's query vector is its store
// table's vector passed through the transform (the snapshot's layout); every term must then
// have its vector (throws kInvalidArgument otherwise).
void FinishPlan(const Snapshot& snapshot, SearchPlan* plan);
// The fused ranking a request names (weights or fusion text), parsed with query::ParseFusion's
// rules; empty when it names none.
std::vector<FusionEntry> RequestedFusion(const v1::SearchRequest& request);
// Terms' scales from a snapshot (a single-table search keeps 1: its distance as it is).
void ApplyScales(const std::map<TableKey, double>& scales, bool fused, SearchSpec* spec);

void FillMatch(const Hit& hit, const SearchSpec& spec, bool fused, v1::Match* match);
Hit HitFromMatch(const v1::Match& match);
void FillResponse(const SearchPlan& plan, const std::vector<Hit>& hits,
                  const SearchCounters& counters, uint64_t snapshot, double search_ms,
                  v1::SearchResponse* response);

}  // namespace textile::query
