#include "server/static_files.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <system_error>
#include <utility>
#include <vector>

#include "models/core/error.hpp"

namespace pageturn::server {

namespace fs = std::filesystem;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

Resolved refuse(Resolved::Status status, std::string reason) {
  return Resolved{status, {}, std::move(reason)};
}

/// True when @p inner is @p root itself or lies below it (both canonical).
bool inside(const fs::path& root, const fs::path& inner) {
  auto r = root.begin(), i = inner.begin();
  for (; r != root.end(); ++r, ++i)
    if (i == inner.end() || *r != *i) return false;
  return true;
}

}  // namespace

WebRoot::WebRoot(const fs::path& root) {
  std::error_code ec;
  root_ = fs::canonical(root, ec);
  if (ec || !fs::is_directory(root_, ec))
    fail_input("--web-root: '" + root.string() + "' is not a directory");
}

Resolved WebRoot::resolve(std::string_view target) const {
  using S = Resolved::Status;
  const auto cut = target.find_first_of("?#");
  const std::string_view raw = target.substr(0, cut);
  if (raw.empty() || raw.front() != '/')
    return refuse(S::bad_request, "the path must start with '/'");

  std::string path;
  path.reserve(raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    char c = raw[k];
    if (c == '%') {
      if (k + 2 >= raw.size()) return refuse(S::bad_request, "a bad percent escape");
      const int hi = hex_value(raw[k + 1]);
      const int lo = hex_value(raw[k + 2]);
      if (hi < 0 || lo < 0) return refuse(S::bad_request, "a bad percent escape");
      c = static_cast<char>(hi * 16 + lo);
      k += 2;
    }
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return refuse(S::bad_request, "a control character in the path");
    if (c == '\\') return refuse(S::bad_request, "a backslash in the path");
    path += c;
  }

  // Segments after the leading '/'; a trailing '/' means the directory's index.
  std::vector<std::string_view> segments;
  const std::string_view p(path);
  std::size_t start = 1;
  bool directory = false;
  while (start <= p.size()) {
    const auto end = std::min(p.find('/', start), p.size());
    const std::string_view seg = p.substr(start, end - start);
    if (seg.empty()) {
      if (end == p.size()) {
        directory = true;
        break;
      }
      return refuse(S::bad_request, "an empty path segment");
    }
    if (seg == "." || seg == "..") return refuse(S::forbidden, "a '.' or '..' path segment");
    segments.push_back(seg);
    start = end + 1;
  }

  fs::path file = root_;
  for (auto seg : segments) file /= fs::path(std::string(seg));
  std::error_code ec;
  if (directory || fs::is_directory(file, ec)) file /= "index.html";
  const fs::path real = fs::canonical(file, ec);
  if (ec) return refuse(S::not_found, "no such file");
  if (!inside(root_, real)) return refuse(S::forbidden, "the path leaves the web root");
  if (!fs::is_regular_file(real, ec)) return refuse(S::not_found, "not a regular file");
  return Resolved{S::ok, real, {}};
}

std::string_view mime_type(std::string_view path) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 24> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".webmanifest", "application/manifest+json"},
      {".svg", "image/svg+xml"},
      {".wasm", "application/wasm"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".webp", "image/webp"},
      {".avif", "image/avif"},
      {".ico", "image/vnd.microsoft.icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".md", "text/markdown; charset=utf-8"},
      {".woff", "font/woff"},
      {".woff2", "font/woff2"},
      {".glb", "model/gltf-binary"},
      {".gltf", "model/gltf+json"},
      {".ktx2", "image/ktx2"},
  }};
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash))
    return "application/octet-stream";
  std::string ext(path.substr(dot));
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& [e, type] : kTypes)
    if (e == ext) return type;
  return "application/octet-stream";
}

}  // namespace pageturn::server
