#include "query/eval/ranking_check.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "query/ranking/fusion_defaults.h"

namespace textile::eval {
namespace fs = std::filesystem;
using nlohmann::json;

std::vector<LabelledEntry> ReadLabelledManifest(const fs::path& manifest) {
  std::ifstream in(manifest);
  if (!in) throw std::runtime_error(manifest.string() + ": cannot read");
  std::vector<LabelledEntry> out;
  std::unordered_set<std::string> seen;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto bad = [&](const std::string& why) {
      return std::runtime_error(manifest.string() + " line " + std::to_string(line_no) + ": " + why);
    };
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw bad("not a JSON object");
    if (!j.contains("id") || !j["id"].is_string()) throw bad("no string id");
    if (!j.contains("class") || !j["class"].is_string() || j["class"].get<std::string>().empty())
      throw bad("sample '" + j["id"].get<std::string>() + "' has no class (needed to judge rankings)");
    LabelledEntry e{j["id"], j["class"]};
    if (!seen.insert(e.id).second) throw bad("id '" + e.id + "' repeated");
    out.push_back(std::move(e));
  }
  return out;
}

query::RetrievalScores ScoreJsonRankings(const std::vector<LabelledEntry>& gallery,
                                         const std::vector<LabelledEntry>& queries,
                                         std::istream& rankings, bool exclude_self) {
  std::unordered_map<std::string, const std::string*> gallery_class;
  std::map<std::string, int> class_size;
  for (const LabelledEntry& g : gallery) {
    gallery_class[g.id] = &g.class_name;
    ++class_size[g.class_name];
  }
  std::unordered_map<std::string, const LabelledEntry*> query_of;
  for (const LabelledEntry& q : queries) query_of[q.id] = &q;
  std::unordered_set<std::string> answered;
  std::vector<query::JudgedRanking> judged;
  int line_no = 0;
  for (std::string line; std::getline(rankings, line);) {
    ++line_no;
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    const auto bad = [&](const std::string& who, const std::string& why) {
      return std::runtime_error("rankings line " + std::to_string(line_no) + " (query '" + who +
                                "'): " + why);
    };
    if (j.is_discarded() || !j.is_object() || !j.contains("query") || !j["query"].is_string() ||
        !j.contains("matches") || !j["matches"].is_array())
      throw bad("?", "not a {\"query\", \"matches\"} object");
    const std::string id = j["query"];
    const auto q = query_of.find(id);
    if (q == query_of.end()) throw bad(id, "not in the query manifest");
    if (!answered.insert(id).second) throw bad(id, "ranked twice");
    const bool self = exclude_self && gallery_class.count(id);
    std::vector<std::string> ranked;
    std::unordered_set<std::string> listed;
    for (const json& m : j["matches"]) {
      if (!m.is_object() || !m.contains("id") || !m["id"].is_string() || !m.contains("class") ||
          !m["class"].is_string())
        throw bad(id, "a match without string id and class");
      const std::string match = m["id"];
      const auto g = gallery_class.find(match);
      if (g == gallery_class.end()) throw bad(id, "match '" + match + "' is not in the gallery");
      if (m["class"] != *g->second)
        throw bad(id, "match '" + match + "' has class '" + m["class"].get<std::string>() +
                          "', the gallery says '" + *g->second + "'");
      if (self && match == id) throw bad(id, "its own id is ranked (--exclude-self not honoured)");
      if (!listed.insert(match).second) throw bad(id, "match '" + match + "' listed twice");
      ranked.push_back(*g->second);
    }
    const auto size = class_size.find(q->second->class_name);
    const int relevant = (size == class_size.end() ? 0 : size->second) - (self ? 1 : 0);
    const int candidates = int(gallery.size()) - (self ? 1 : 0);
    if (int(ranked.size()) > candidates) throw bad(id, "more matches than candidates");
    judged.push_back(query::Judge(q->second->class_name, ranked, relevant, candidates));
  }
  for (const LabelledEntry& q : queries)
    if (!answered.count(q.id)) throw std::runtime_error("query '" + q.id + "': no ranking");
  return query::Score(judged);
}

namespace {

bool IsDefaultFused(const json& row) {
  return row["method"] == "fused" && (row["data"] == "albedo" || row["data"] == "photometric");
}

ReplayRow MakeReplay(const json& row) {
  ReplayRow r{row["table"], {}, row};
  if (IsDefaultFused(row)) return r;  // the service's default: no method, no fusion
  if (row["method"] == "fused")
    r.query_args = {"--fuse", r.table};
  else
    r.query_args = {"--method", row["method"], "--data", row["data"]};
  return r;
}

}  // namespace

std::vector<ReplayRow> ReplayRows(const json& results, const std::string& set, bool all) {
  std::vector<const json*> rows;
  if (results.contains("retrieval"))
    for (const json& row : results["retrieval"])
      if (row.value("set", "") == set) rows.push_back(&row);
  if (rows.empty()) throw std::runtime_error("results: no retrieval rows of set '" + set + "'");
  const auto fused = std::find_if(rows.begin(), rows.end(), [](const json* r) { return IsDefaultFused(*r); });
  if (fused == rows.end())
    throw std::runtime_error("results: set '" + set + "' has no default fused row");
  std::vector<ReplayRow> out;
  if (all) {
    std::set<std::string> seen;
    for (const json* row : rows)
      if (seen.insert((*row)["table"].get<std::string>()).second) out.push_back(MakeReplay(*row));
    return out;
  }
  out.push_back(MakeReplay(**fused));
  const json* best = nullptr;
  for (const json* row : rows)
    if ((*row)["method"] != "fused" && (!best || (*row)["map"].get<double>() > (*best)["map"].get<double>()))
      best = row;
  if (best) out.push_back(MakeReplay(*best));
  return out;
}

std::vector<std::string> ReplayTables(const std::vector<ReplayRow>& rows) {
  std::set<std::string> tables;
  for (const ReplayRow& r : rows) {
    if (r.row["method"] != "fused") {
      tables.insert(r.table);
      continue;
    }
    for (const query::FusionEntry& e : query::ParseFusion(r.table)) tables.insert(query::TableName(e));
  }
  return {tables.begin(), tables.end()};
}

}  // namespace textile::eval
