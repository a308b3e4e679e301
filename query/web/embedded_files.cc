#include "query/web/embedded_files.h"

namespace textile::web {

const EmbeddedFile* FindEmbeddedFile(const std::string& path) {
  const std::string wanted = path == "/" ? "/index.html" : path;
  for (const EmbeddedFile& file : EmbeddedFiles())
    if (file.path == wanted) return &file;
  return nullptr;
}

std::string ContentTypeOf(const std::string& path) {
  const auto ends = [&](std::string_view suffix) {
    return path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (path == "/" || ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".png")) return "image/png";
  return "application/octet-stream";
}

}  // namespace textile::web
