#include "query/search/search_plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <set>
#include <utility>

#include "indexer/core/sample_error.h"
#include "indexer/io/image_header.h"

namespace textile::query {
namespace {

[[noreturn]] void Invalid(const std::string& message) {
  throw SearchError(SearchErrorCode::kInvalidArgument, message);
}

std::string LoadedTables(const CatalogueInfo& info) {
  std::string out;
  for (const auto& [key, table] : info.tables) out += (out.empty() ? "" : ", ") + key.ToString();
  return out.empty() ? "none" : out;
}

// A valid and loaded table, or kInvalidArgument naming what is valid.
void CheckTable(const TableKey& key, const CatalogueInfo& info) {
  if (!info.tables.count(key))
    Invalid("table " + key.ToString() + " is not loaded (loaded: " + LoadedTables(info) + ")");
}

TableKey CheckTable(const std::string& method, const std::string& data, const CatalogueInfo& info) {
  TableKey key;
  try {
    key = MakeTableKey(method, data);
  } catch (const std::invalid_argument& e) {
    Invalid(e.what());
  }
  CheckTable(key, info);
  return key;
}

// A loaded table read from this store table (itself or a transformed one).
const TableInfo* LoadedFrom(const TableKey& base, const CatalogueInfo& info) {
  for (const auto& [key, table] : info.tables)
    if (key.Base() == base) return &table;
  return nullptr;
}

// An upload's images (a capture's mask last), as their headers declare them (io::ReadImageHeader:
// PNG, TIFF or JPEG by signature, else refused by name): each within the process's pixel limit
// (--max-image-pixels), all of a capture of one size, together within limits.max_upload_pixels.
// Checked before anything is decoded.
void CheckUploadPixels(const std::vector<std::pair<std::string, const std::string*>>& images,
                       const std::string& id, const RequestLimits& limits) {
  uint64_t pixels = 0;
  std::optional<io::ImageHeader> first;
  for (const auto& [field, bytes] : images) {
    if (bytes->empty()) continue;  // no mask
    io::ImageHeader h;
    try {
      h = io::CheckImageHeader(*bytes, field, id);
    } catch (const SampleError& e) {
      const bool over = e.cause().find("--max-image-pixels") != std::string::npos;
      throw SearchError(over ? SearchErrorCode::kResourceExhausted : SearchErrorCode::kInvalidArgument,
                        e.what());
    }
    if (first && (h.width != first->width || h.height != first->height))
      Invalid(id + ": " + field + " declares " + h.Shape() + ", " + images[0].first + " " +
              first->Shape() + ": a capture's images are of one size");
    if (!first) first = h;
    pixels += std::min(h.pixels(), limits.max_upload_pixels + 1);
  }
  if (pixels > limits.max_upload_pixels)
    throw SearchError(SearchErrorCode::kResourceExhausted,
                      id + ": the uploaded images hold more than " +
                          std::to_string(limits.max_upload_pixels) +
                          " pixels, the server's limit (--max-upload-pixels)");
}

// Every name a request carries within limits.max_name (a fusion text's terms each), checked
// before any is parsed: the errors that name a bad one quote it, and a status message past
// gRPC's metadata limit (8 KiB) reaches the caller as RESOURCE_EXHAUSTED instead of the cause.
void CheckNameLengths(const v1::SearchRequest& request, const RequestLimits& limits) {
  std::string field;
  size_t longest = limits.max_name;
  const auto check = [&](size_t size, const std::function<std::string()>& name) {
    if (size <= longest) return;
    longest = size;
    field = name();
  };
  const auto named = [](const std::string& name) { return [name] { return name; }; };
  check(request.sample_id().size(), named("sample_id"));
  check(request.query_id().size(), named("query_id"));
  check(request.filter().class_name().size(), named("filter.class_name"));
  check(request.filter().id_prefix().size(), named("filter.id_prefix"));
  check(request.method().size(), named("method"));
  check(request.data().size(), named("data"));
  const std::string& fusion = request.fusion();
  for (size_t start = 0, term = 0; start <= fusion.size(); ++term) {
    const size_t comma = std::min(fusion.find(',', start), fusion.size());
    check(comma - start, [term] { return "fusion term " + std::to_string(term); });
    start = comma + 1;
  }
  for (int i = 0; i < request.weights_size(); ++i) {
    const v1::FusionWeight& w = request.weights(i);
    const auto at = [i](const char* part) {
      return [i, part] { return "weights[" + std::to_string(i) + "]." + part; };
    };
    check(w.method().size(), at("method"));
    check(w.data().size(), at("data"));
    check(w.transform().size(), at("transform"));
  }
  for (int i = 0; request.has_vectors() && i < request.vectors().vectors_size(); ++i) {
    const v1::FeatureQuery& q = request.vectors().vectors(i);
    check(q.method().size(), [i] { return "vectors[" + std::to_string(i) + "].method"; });
    check(q.data().size(), [i] { return "vectors[" + std::to_string(i) + "].data"; });
  }
  if (field.empty()) return;
  Invalid(field + " is " + std::to_string(longest) + " characters, longer than the " +
                 std::to_string(limits.max_name) + " the server takes for an id or name");
}

}  // namespace

void PlanSearch(const v1::SearchRequest& request, const CatalogueInfo& info,
                const QueryFeaturizer& featurizer, const RequestLimits& limits, SearchPlan* plan) {
  *plan = SearchPlan();
  SearchSpec& spec = plan->spec;
  CheckNameLengths(request, limits);

  // The ranking.
  if (!request.method().empty() || !request.data().empty()) {
    if (request.method().empty() || request.data().empty())
      Invalid("method and data go together (methods: " + ValidMethodNames() +
              "; data: " + ValidDataNames() + ")");
    if (request.weights_size() > 0)
      Invalid("weights are for a fused ranking; leave method and data empty");
    spec.terms.push_back({CheckTable(request.method(), request.data(), info), 1.0, 1.0});
  } else {
    plan->fused = true;
    std::vector<FusionEntry> entries;
    try {
      entries = RequestedFusion(request);
    } catch (const std::invalid_argument& e) {
      Invalid(e.what());
    }
    for (const FusionEntry& e : entries) {
      const TableKey key = KeyOf(e);
      CheckTable(key, info);
      spec.terms.push_back({key, e.weight, 1.0});
    }
    if (spec.terms.empty()) {
      plan->default_fusion = true;
      for (const auto& [key, table] : info.tables) plan->catalogue.push_back(key);
    }
  }

  // k, filter, mode.
  if (request.k() < 0) Invalid("k must be positive (0: 10)");
  spec.k = request.k() == 0 ? 10 : request.k();
  if (spec.k > limits.max_k)
    throw SearchError(SearchErrorCode::kResourceExhausted,
                      "k " + std::to_string(spec.k) + " is above the server's limit " +
                          std::to_string(limits.max_k) + " (--max-k)");
  spec.class_name = request.filter().class_name();
  spec.id_prefix = request.filter().id_prefix();
  switch (request.mode()) {
    case v1::EXACT: spec.mode = SearchMode::kExact; break;
    case v1::APPROXIMATE: spec.mode = SearchMode::kApproximate; break;
    case v1::BRUTE_FORCE: spec.mode = SearchMode::kBruteForce; break;
    default:
      Invalid("unknown mode " + std::to_string(request.mode()));
  }

  // The query.
  plan->query_id = request.query_id();
  const std::string id = plan->query_id.empty() ? "query" : plan->query_id;
  try {
    switch (request.query_case()) {
      case v1::SearchRequest::kSampleId:
        if (request.sample_id().empty()) Invalid("sample_id is empty");
        plan->sample_id = request.sample_id();
        if (plan->query_id.empty()) plan->query_id = plan->sample_id;
        break;
      case v1::SearchRequest::kImage:
        if (request.image().empty()) Invalid("the image is empty");
        CheckUploadPixels({{"field image", &request.image()}}, id, limits);
        plan->vectors = featurizer.FromImage(request.image(), id);
        break;
      case v1::SearchRequest::kCapture: {
        std::vector<std::pair<std::string, const std::string*>> images;
        for (int i = 0; i < request.capture().images_size(); ++i)
          images.push_back(
              {"field capture.images[" + std::to_string(i) + "]", &request.capture().images(i)});
        images.push_back({"field capture.mask", &request.capture().mask()});
        CheckUploadPixels(images, id, limits);
        plan->vectors = featurizer.FromCapture(request.capture(), id);
        break;
      }
      case v1::SearchRequest::kVectors:
        for (const v1::FeatureQuery& q : request.vectors().vectors()) {
          TableKey key;
          try {
            key = MakeTableKey(q.method(), q.data());
          } catch (const std::invalid_argument& e) {
            Invalid(e.what());
          }
          const TableInfo* table = LoadedFrom(key, info);
          if (!table)
            Invalid("no table from " + key.ToString() +
                    " is loaded (loaded: " + LoadedTables(info) + ")");
          if (plan->vectors.count(key)) Invalid("vectors name " + key.ToString() + " twice");
          const int dims = table->dims;
          if (q.values_size() != dims)
            Invalid(key.ToString() + " vector has " + std::to_string(q.values_size()) +
                    " values; the table's have " + std::to_string(dims));
          for (float v : q.values())
            if (!std::isfinite(v)) Invalid(key.ToString() + " vector is not finite");
          plan->vectors[key].assign(q.values().begin(), q.values().end());
        }
        if (plan->vectors.empty()) Invalid("vectors holds no vector");
        break;
      default:
        Invalid("the request names no query (sample_id, image, capture or vectors)");
    }
  } catch (const SampleError& e) {
    Invalid(e.what());
  }
  if (request.exclude_self()) {
    if (plan->query_id.empty())
      Invalid("exclude_self needs the query's id (query_id) for an uploaded query");
    spec.exclude_id = plan->query_id;
  }
}

std::vector<double> ScalePyramid(int n) {
  if (n != 1 && n != 3 && n != 5)
    throw std::invalid_argument("scales must be 0 (the server's default), 1 (off), 3 or 5; got " +
                                std::to_string(n));
  std::vector<double> zooms{1.0};
  for (int j = -(n - 1) / 2; j <= (n - 1) / 2; ++j)
    if (j != 0) zooms.push_back(std::exp2(j / 4.0));
  return zooms;
}

void PlanSearches(const v1::SearchRequest& request, const CatalogueInfo& info,
                  const QueryFeaturizer& featurizer, const RequestLimits& limits,
                  std::vector<SearchPlan>* plans) {
  plans->clear();
  std::vector<double> zooms;
  try {
    zooms = ScalePyramid(request.scales() == 0 ? limits.default_scales : request.scales());
  } catch (const std::invalid_argument& e) {
    Invalid(e.what());
  }
  plans->emplace_back();
  PlanSearch(request, info, featurizer, limits, &plans->front());
  const bool upload = request.query_case() == v1::SearchRequest::kImage ||
                      request.query_case() == v1::SearchRequest::kCapture;
  if (!upload) return;
  const std::string id = request.query_id().empty() ? "query" : request.query_id();
  try {
    for (size_t z = 1; z < zooms.size(); ++z) {
      SearchPlan zoomed = plans->front();
      zoomed.zoom = zooms[z];
      zoomed.vectors = request.query_case() == v1::SearchRequest::kImage
                           ? featurizer.FromImage(request.image(), id, zooms[z])
                           : featurizer.FromCapture(request.capture(), id, zooms[z]);
      plans->push_back(std::move(zoomed));
    }
  } catch (const SampleError& e) {
    Invalid(e.what());
  }
}

void ResolveStoredQuery(const Snapshot& snapshot, SearchPlan* plan) {
  if (plan->sample_id.empty()) return;
  const auto where = snapshot.Find(plan->sample_id);
  if (!where) throw SampleNotFound(plan->sample_id);
  const Segment& segment = *snapshot.segments[where->segment];
  for (const auto& [key, table] : segment.tables()) {
    const int32_t row = segment.row(key, where->slot);
    if (row >= 0) plan->vectors[key].assign(table.row_values(row).begin(), table.row_values(row).end());
  }
}

std::vector<FusionEntry> RequestedFusion(const v1::SearchRequest& request) {
  if (!request.fusion().empty() && request.weights_size() > 0)
    throw std::invalid_argument("give a fused ranking as weights or as fusion text, not both");
  if (!request.fusion().empty()) return ParseFusion(request.fusion());
  if (request.weights_size() == 0) return {};
  // The same rules as the text form: each weight as "method/data[~transform]:weight" (0, the
  // unset value: weight 1, as a term without ":weight").
  std::string text;
  for (const v1::FusionWeight& w : request.weights()) {
    if (!text.empty()) text += ',';
    text += w.method() + "/" + w.data();
    if (!w.transform().empty() && w.transform() != "none") text += "~" + w.transform();
    if (w.weight() != 0) {
      char weight[40];
      std::snprintf(weight, sizeof weight, "%.17g", w.weight());
      text += std::string(":") + weight;
    }
  }
  return ParseFusion(text);
}

void FinishPlan(const Snapshot& snapshot, SearchPlan* plan) {
  auto& terms = plan->spec.terms;
  const std::string query = plan->sample_id.empty() ? "the query" : "sample '" + plan->sample_id + "'";
  if (plan->default_fusion) {
    std::vector<TableKey> has;
    for (const auto& [key, values] : plan->vectors) has.push_back(key);
    terms.clear();
    std::string missing;
    for (const auto& [key, weight] :
         DefaultFusionTerms(has, DataTypesOf(plan->catalogue), snapshot.ranking.get())) {
      terms.push_back({key, weight, 1.0});
      if (std::find(plan->catalogue.begin(), plan->catalogue.end(), key) == plan->catalogue.end())
        missing += (missing.empty() ? "" : ", ") + key.ToString();
    }
    if (!missing.empty())
      Invalid("the default fused ranking for " + query + " needs tables that are not " +
              "loaded: " + missing + " (serve them, or name a method or weights)");
  }
  // Transformed terms: the query's store-table vector through the table's transform.
  const auto layouts = snapshot.Layouts();
  for (const SearchTerm& t : terms) {
    if (plan->vectors.count(t.key) || t.key.transform == Transform::kNone) continue;
    const auto base = plan->vectors.find(t.key.Base());
    const auto layout = layouts.find(t.key);
    if (base == plan->vectors.end() || layout == layouts.end()) continue;
    std::vector<float> values = base->second;
    if (int(values.size()) != layout->second->dims())
      Invalid(query + " " + base->first.ToString() + " vector has " +
              std::to_string(values.size()) + " values; the table's have " +
              std::to_string(layout->second->dims()));
    try {
      layout->second->ApplyTransform(values, plan->query_id);
    } catch (const std::invalid_argument& e) {
      Invalid(e.what());
    }
    plan->vectors[t.key] = std::move(values);
  }
  for (const SearchTerm& t : terms) {
    if (plan->vectors.count(t.key)) continue;
    // A shard without any row of the table has nothing to transform with and nothing to find.
    if (t.key.transform != Transform::kNone && plan->vectors.count(t.key.Base()) &&
        !layouts.count(t.key))
      continue;
    Invalid(query + " has no " + t.key.Base().ToString() + " vector" +
            (plan->sample_id.empty() ? " (a plain image has albedo data only)" : ""));
  }
  // A fused ranking's rotation_deg comes from its highest-weighted directional term (Search);
  // without one (the photometric default: MR8, MR4 and Schmid are rotation invariant) from the
  // query's gabor vector of the first term's data type, computed for the matches only.
  plan->spec.rotation.reset();
  if (plan->fused &&
      std::none_of(terms.begin(), terms.end(), [&](const SearchTerm& t) {
        const auto l = layouts.find(t.key);
        return l != layouts.end() && l->second->directional();
      })) {
    const TableKey gabor{features::ToString(features::Method::kGabor), terms.front().key.data};
    if (plan->vectors.count(gabor) && layouts.count(gabor)) plan->spec.rotation = gabor;
  }
  std::erase_if(plan->vectors, [&](const auto& entry) {
    return std::none_of(terms.begin(), terms.end(),
                        [&](const SearchTerm& t) { return t.key == entry.first; }) &&
           !(plan->spec.rotation && entry.first == *plan->spec.rotation);
  });
}

SearchError SampleNotFound(const std::string& id) {
  return SearchError(SearchErrorCode::kNotFound, "sample '" + id + "' is not in the catalogue");
}

void ApplyScales(const std::map<TableKey, double>& scales, bool fused, SearchSpec* spec) {
  if (!fused) return;
  for (SearchTerm& t : spec->terms) {
    auto it = scales.find(t.key);
    t.scale = it == scales.end() ? 1.0 : it->second;
  }
}

void FillMatch(const Hit& hit, const SearchSpec& spec, bool fused, v1::Match* match) {
  match->set_id(hit.id);
  match->set_class_name(hit.class_name);
  match->set_distance(hit.distance);
  match->set_rotation_deg(hit.rotation_deg);
  match->set_scale(1);
  if (!fused) return;
  for (size_t t = 0; t < hit.terms.size() && t < spec.terms.size(); ++t) {
    v1::MethodDistance* m = match->add_method_distances();
    m->set_method(spec.terms[t].key.method);
    m->set_data(spec.terms[t].key.data);
    if (spec.terms[t].key.transform != Transform::kNone)
      m->set_transform(ToString(spec.terms[t].key.transform));
    m->set_distance(hit.terms[t].distance);
    m->set_rotation_deg(hit.terms[t].rotation_deg);
  }
}

Hit HitFromMatch(const v1::Match& match) {
  Hit hit;
  hit.id = match.id();
  hit.class_name = match.class_name();
  hit.distance = match.distance();
  hit.rotation_deg = match.rotation_deg();
  for (const auto& m : match.method_distances()) hit.terms.push_back({m.distance(), m.rotation_deg()});
  return hit;
}

void FillResponse(const SearchPlan& plan, const std::vector<Hit>& hits,
                  const SearchCounters& counters, uint64_t snapshot, double search_ms,
                  v1::SearchResponse* response) {
  for (const Hit& hit : hits) FillMatch(hit, plan.spec, plan.fused, response->add_matches());
  response->set_query_id(plan.query_id);
  if (plan.fused) {
    response->set_method("fused");
    for (const SearchTerm& t : plan.spec.terms) {
      v1::FusionWeight* w = response->add_fusion();
      w->set_method(t.key.method);
      w->set_data(t.key.data);
      if (t.key.transform != Transform::kNone) w->set_transform(ToString(t.key.transform));
      w->set_weight(t.weight);
      w->set_scale(t.scale);
    }
  } else {
    response->set_method(plan.spec.terms[0].key.method);
    response->set_data(plan.spec.terms[0].key.data);
  }
  response->set_snapshot(snapshot);
  v1::SearchStats* stats = response->mutable_stats();
  stats->set_candidates(counters.candidates);
  stats->set_refined(counters.refined);
  stats->set_clusters_visited(counters.clusters_visited);
  stats->set_clusters_total(counters.clusters_total);
  stats->set_search_ms(search_ms);
}

}  // namespace textile::query
