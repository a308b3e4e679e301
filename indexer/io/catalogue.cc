#include "indexer/io/catalogue.h"

#include <fstream>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace textile::io {
namespace fs = std::filesystem;

bool IsInsideRoot(const fs::path& path, const fs::path& root) {
  std::error_code ec;
  const fs::path real_root = fs::weakly_canonical(root, ec);
  const fs::path real_path = fs::weakly_canonical(path, ec);
  auto r = real_root.begin(), p = real_path.begin();
  for (; r != real_root.end(); ++r, ++p) {
    if (r->empty()) continue;  // trailing separator
    if (p == real_path.end() || *p != *r) return false;
  }
  return true;
}

Catalogue ReadCatalogue(const fs::path& manifest, const CatalogueOptions& options) {
  std::ifstream in(manifest);
  if (!in) throw std::runtime_error("cannot read manifest " + manifest.string());
  Catalogue catalogue;
  catalogue.manifest = fs::absolute(manifest).lexically_normal();
  catalogue.root = options.root.empty() ? catalogue.manifest.parent_path()
                                        : fs::absolute(options.root).lexically_normal();
  const fs::path base = catalogue.manifest.parent_path();
  std::set<std::string> seen;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a
                                                     // number beyond a double (1e999999)
      catalogue.issues.push_back({line, "", std::string("malformed JSON: ") + e.what(), false});
      continue;
    }
    if (!j.is_object() || !j.contains("id") || !j["id"].is_string() || j["id"].get<std::string>().empty()) {
      catalogue.issues.push_back({line, "", "line needs a non-empty string \"id\"", false});
      continue;
    }
    CatalogueEntry entry;
    entry.id = j["id"].get<std::string>();
    entry.line = line;
    if (!j.contains("path") || !j["path"].is_string() || j["path"].get<std::string>().empty()) {
      catalogue.issues.push_back({line, entry.id, "line needs a non-empty string \"path\"", false});
      continue;
    }
    if (j.contains("class") && !j["class"].is_null()) {
      if (!j["class"].is_string()) {
        catalogue.issues.push_back({line, entry.id, "\"class\" must be a string", false});
        continue;
      }
      entry.class_name = j["class"].get<std::string>();
    }
    if (!seen.insert(entry.id).second) {
      catalogue.issues.push_back({line, entry.id, "duplicate id '" + entry.id + "' (first use wins)", false});
      continue;
    }
    entry.path_text = j["path"].get<std::string>();
    const fs::path raw(entry.path_text);
    entry.path = (raw.is_absolute() ? raw : base / raw).lexically_normal();
    if (!options.allow_outside_root && !IsInsideRoot(entry.path, catalogue.root)) {
      catalogue.issues.push_back({line, entry.id,
                                  "path '" + entry.path_text + "' escapes the catalogue root " +
                                      catalogue.root.string() + " (pass --allow-outside-root)",
                                  true});
      continue;
    }
    catalogue.entries.push_back(std::move(entry));
  }
  return catalogue;
}

}  // namespace textile::io
