#include "web_files.h"

#include <fstream>
#include <iterator>
#include <stdexcept>

namespace strider::server {
namespace {

std::string read_file(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("web root: cannot read " + path.string());
  return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

}  // namespace

std::string_view content_type_of(std::string_view file_name) {
  static constexpr std::pair<std::string_view, std::string_view> types[] = {
      {".html", "text/html; charset=utf-8"},  {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},    {".json", "application/json"},
      {".map", "application/json"},           {".svg", "image/svg+xml"},
      {".png", "image/png"},                  {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
  };
  for (const auto& [extension, type] : types) {
    if (file_name.ends_with(extension)) return type;
  }
  return "application/octet-stream";
}

WebFiles::WebFiles(const std::filesystem::path& root) {
  if (!std::filesystem::is_directory(root)) throw std::runtime_error("web root: " + root.string() + " is not a directory");
  std::size_t total = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string url = std::string("/").append(entry.path().lexically_relative(root).generic_string());
    WebFile file{std::string(content_type_of(url)), read_file(entry.path())};
    total += file.body.size();
    if (total > max_total_bytes) throw std::runtime_error("web root: " + root.string() + " holds more than 64 MiB");
    files_.emplace(url, std::move(file));
  }
}

const WebFile* WebFiles::find(std::string_view target) const {
  target = target.substr(0, target.find('?'));
  if (target == "/") target = "/index.html";
  const auto found = files_.find(target);
  return found == files_.end() ? nullptr : &found->second;
}

}  // namespace strider::server
