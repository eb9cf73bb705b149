#pragma once
// The files striderd serves at / on its HTTP port: the web viewer (client-examples/web), read into
// memory once at start. Serving from memory means no request touches the file system, so no target
// can reach outside the web root, and a file changed on disk does not change a running server.

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace strider::server {

struct WebFile {
  std::string content_type;
  std::string body;
};

class WebFiles {
 public:
  static constexpr std::size_t max_total_bytes = 64 * 1024 * 1024;

  WebFiles() = default;
  // Reads every regular file under `root`, recursively. Throws std::runtime_error when `root` is not
  // a directory or its files exceed max_total_bytes.
  explicit WebFiles(const std::filesystem::path& root);

  // The file for a request target: "/" is "/index.html"; a query string is ignored. Null when no
  // such file was read.
  const WebFile* find(std::string_view target) const;
  bool empty() const { return files_.empty(); }
  std::size_t size() const { return files_.size(); }

 private:
  std::map<std::string, WebFile, std::less<>> files_;  // by URL path, "/viewer.js"
};

// The MIME type for a file name's extension; application/octet-stream for one not known.
std::string_view content_type_of(std::string_view file_name);

}  // namespace strider::server
