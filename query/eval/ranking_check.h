#pragma once

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "query/eval/retrieval_metrics.h"

namespace textile::eval {

// The check that a report's figures are what a user gets from the query service: the
// rankings textile-query --json printed (one line per query: {"query": ID, "matches": [{"id",
// "class", "distance", "rotation_deg"}, ...]}) are scored with the report's own scorer
// (query::Judge, query::Score) and compared with the report's results.json rows.

// A labelled sample of a replay manifest ({"id", "path", "class"} lines).
struct LabelledEntry {
  std::string id;
  std::string class_name;
};
// The id and class of every line; throws std::runtime_error naming the manifest and line when a
// line is malformed, repeats an id or has no class.
std::vector<LabelledEntry> ReadLabelledManifest(const std::filesystem::path& manifest);

// Scores the JSON lines of `rankings` (the gallery indexed in the store, the queries sent):
// every query exactly once, every match a gallery id whose class is the gallery's, no match
// twice; with exclude_self the query's own id (when it is in the gallery) is neither a match nor
// a candidate. R = the gallery items of the query's class (less the query), N = the gallery (less
// the query): a list shorter than N counts its missing relevant items as 0 (query::Judge).
// Throws std::runtime_error naming the query and the cause on any violation.
query::RetrievalScores ScoreJsonRankings(const std::vector<LabelledEntry>& gallery,
                                         const std::vector<LabelledEntry>& queries,
                                         std::istream& rankings, bool exclude_self);

// One ranking of a results.json set to replay through textile-query: the row's `table` and the
// textile-query arguments that ask for it ("--method M --data D" for a stored table, none for
// the set's default fused ranking, "--fuse TABLE" for the others).
struct ReplayRow {
  std::string table;
  std::vector<std::string> query_args;
  nlohmann::json row;  // the results.json row (p_at_1, map, ...)
};
// The rows of `set` in results.json["retrieval"]: with all = false the default fused ranking and
// the best single stored table by mAP (ties: the first); with all = true every distinct table.
// Throws std::runtime_error when the set has no rows or no default fused row.
std::vector<ReplayRow> ReplayRows(const nlohmann::json& results, const std::string& set, bool all);
// The tables a server must load to answer those rows ("method/data[~transform]", sorted).
std::vector<std::string> ReplayTables(const std::vector<ReplayRow>& rows);

}  // namespace textile::eval
