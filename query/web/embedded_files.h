#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace textile::web {

// A file of query/web/static/ compiled into the binary (embed_files.cmake).
struct EmbeddedFile {
  std::string path;       // "/index.html"
  std::string_view bytes;
};

const std::vector<EmbeddedFile>& EmbeddedFiles();

// The embedded file served at `path` ("/" is "/index.html"), or null.
const EmbeddedFile* FindEmbeddedFile(const std::string& path);

// The Content-Type of a file by its extension (html, js, css, svg, png; else octet-stream).
std::string ContentTypeOf(const std::string& path);

}  // namespace textile::web
