#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace textile::io {

// One sample of a catalogue (docs/formats.md, "Catalogue manifests"): a line {"id", "path",
// "class"} of manifest.jsonl.
struct CatalogueEntry {
  std::string id;
  std::string class_name;
  std::string path_text;        // as written in the manifest
  std::filesystem::path path;   // resolved against the manifest's directory, lexically normal
  int line = 0;                 // 1-based line in the manifest
};

// A line that could not become an entry; `sample` is set when the line named an id.
struct CatalogueIssue {
  int line = 0;
  std::string sample;
  std::string cause;
  bool sample_error = false;  // true: an error of that sample (path outside root); else of the line
};

struct Catalogue {
  std::filesystem::path manifest;
  std::filesystem::path root;   // the manifest's directory unless --root says otherwise
  std::vector<CatalogueEntry> entries;
  std::vector<CatalogueIssue> issues;
};

struct CatalogueOptions {
  std::filesystem::path root;       // empty: the manifest's directory
  bool allow_outside_root = false;  // accept paths that resolve outside root
};

// Parses a JSON Lines manifest. Blank lines are skipped; malformed JSON, a missing or non-string
// id or path, and a repeated id (the second and later occurrences) become issues; a path that
// escapes the root is an issue of that sample unless allowed. Throws std::runtime_error only if
// the manifest itself cannot be read.
Catalogue ReadCatalogue(const std::filesystem::path& manifest, const CatalogueOptions& options = {});

// True when `path` (absolute, lexically normal) lies inside `root`, following symlinks of both
// when they exist, so a link out of the catalogue counts as outside.
bool IsInsideRoot(const std::filesystem::path& path, const std::filesystem::path& root);

}  // namespace textile::io
