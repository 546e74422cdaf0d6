#include "server/static_files.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>
#include <vector>

#include "models/core/error.hpp"
#include "server/text.hpp"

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
    // Dotfiles (.git, .env, an editor's backup) are not served, nor said to exist.
    if (seg.front() == '.') return refuse(S::not_found, "a hidden file");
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
  // Nor one reached through a link whose target is hidden.
  for (const auto& part : real.lexically_relative(root_))
    if (const std::string name = part.string(); !name.empty() && name.front() == '.' && name != ".")
      return refuse(S::not_found, "a hidden file");
  if (!fs::is_regular_file(real, ec)) return refuse(S::not_found, "not a regular file");
  return Resolved{S::ok, real, {}};
}

namespace {

/// The extension of the last segment of @p path, lower case, with its dot.
std::string extension(std::string_view path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return {};
  return ascii_lower(path.substr(dot));
}

}  // namespace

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
  const std::string ext = extension(path);
  if (ext.empty()) return "application/octet-stream";
  for (const auto& [e, type] : kTypes)
    if (e == ext) return type;
  return "application/octet-stream";
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// A charge per cache entry besides its bytes (the key, the node, the map slot).
constexpr std::size_t kEntryOverhead = 128;

}  // namespace

std::optional<FileVersion> file_version(const fs::path& file) {
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec) return std::nullopt;
  const auto mtime = fs::last_write_time(file, ec);
  if (ec) return std::nullopt;
  return FileVersion{size, static_cast<std::int64_t>(mtime.time_since_epoch().count())};
}

std::string make_etag(const FileVersion& version, bool gzip) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "\"%jx-%jx%s\"", static_cast<std::uintmax_t>(version.size),
                static_cast<std::uintmax_t>(version.mtime), gzip ? "-gz" : "");
  return buf;
}

bool etag_matches(std::string_view if_none_match, std::string_view etag) {
  std::string_view rest = trim(if_none_match);
  if (rest == "*") return true;
  while (!rest.empty()) {
    rest = trim(rest);
    if (rest.substr(0, 2) == "W/") rest.remove_prefix(2);
    if (rest.empty() || rest.front() != '"') return false;
    const auto close = rest.find('"', 1);
    if (close == std::string_view::npos) return false;
    if (rest.substr(0, close + 1) == etag) return true;
    rest = trim(rest.substr(close + 1));
    if (!rest.empty() && rest.front() != ',') return false;
    if (!rest.empty()) rest.remove_prefix(1);
  }
  return false;
}

bool accepts_gzip(std::string_view accept_encoding) {
  double gzip_q = -1, any_q = -1;  // -1: not mentioned
  std::size_t start = 0;
  while (start <= accept_encoding.size()) {
    const auto comma = std::min(accept_encoding.find(',', start), accept_encoding.size());
    const std::string_view item = accept_encoding.substr(start, comma - start);
    start = comma + 1;
    const auto semi = std::min(item.find(';'), item.size());
    const std::string coding = ascii_lower(trim(item.substr(0, semi)));
    if (coding.empty()) continue;
    double q = 1;
    std::string_view params = item.substr(semi);
    while (!params.empty()) {
      params.remove_prefix(1);  // the ';'
      const auto next = std::min(params.find(';'), params.size());
      const std::string_view param = trim(params.substr(0, next));
      if (param.size() > 2 && (param[0] == 'q' || param[0] == 'Q') && param[1] == '=')
        q = std::strtod(std::string(param.substr(2)).c_str(), nullptr);
      params = params.substr(next);
    }
    if (coding == "gzip" || coding == "x-gzip")
      gzip_q = std::max(gzip_q, q);
    else if (coding == "*")
      any_q = q;
  }
  return gzip_q >= 0 ? gzip_q > 0 : any_q > 0;
}

bool compressible(std::string_view path) {
  static constexpr std::array<std::string_view, 11> kText{".html", ".htm",  ".js",  ".mjs",
                                                          ".css",  ".json", ".map", ".webmanifest",
                                                          ".svg",  ".txt",  ".md"};
  const std::string ext = extension(path);
  return std::find(kText.begin(), kText.end(), ext) != kText.end();
}

bool content_named(std::string_view path) {
  const auto slash = path.find_last_of('/');
  const std::string_view name = slash == std::string_view::npos ? path : path.substr(slash + 1);
  const auto ext = name.find_last_of('.');
  if (ext == std::string_view::npos || ext == 0) return false;
  const auto dot = name.find_last_of('.', ext - 1);
  if (dot == std::string_view::npos || dot == 0) return false;
  const std::string_view hash = name.substr(dot + 1, ext - dot - 1);
  if (hash.size() < 8 || hash.size() > 64) return false;
  return std::all_of(hash.begin(), hash.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::string gzip_compress(std::string_view data) {
  if (data.size() > (std::size_t{1} << 30)) return {};  // one deflate call; files are far smaller
  z_stream zs{};
  // windowBits 15 + 16: a gzip header and trailer instead of zlib's.
  if (deflateInit2(&zs, Z_BEST_COMPRESSION, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY) != Z_OK)
    return {};
  std::string out(deflateBound(&zs, static_cast<uLong>(data.size())), '\0');
  // zlib reads through a non-const pointer but does not write through it.
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  if (status != Z_STREAM_END) return {};
  return out;
}

GzipCache::GzipCache(std::size_t max_bytes) : max_bytes_(max_bytes) {}

std::shared_ptr<const std::string> GzipCache::get(const fs::path& file,
                                                  const FileVersion& version) {
  const std::string key = file.string();
  {
    const std::lock_guard lock(mutex_);
    const auto it = entries_.find(key);
    if (it != entries_.end() && it->second.version == version) {
      lru_.splice(lru_.begin(), lru_, it->second.age);
      return it->second.gzip;
    }
  }
  if (version.size > kMaxFileBytes) return nullptr;
  std::string data;
  {
    std::ifstream in(file, std::ios::binary);
    if (!in) return nullptr;
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) return nullptr;
  }
  // A file rewritten while it was read is not cached under either version.
  if (data.size() != version.size || file_version(file) != version) return nullptr;
  std::string packed = gzip_compress(data);
  std::shared_ptr<const std::string> gzip;
  if (!packed.empty() && packed.size() < data.size())
    gzip = std::make_shared<const std::string>(std::move(packed));
  insert(key, version, gzip);
  return gzip;
}

void GzipCache::insert(const std::string& key, const FileVersion& version,
                       std::shared_ptr<const std::string> gzip) {
  const std::size_t charge = (gzip ? gzip->size() : 0) + key.size() + kEntryOverhead;
  const std::lock_guard lock(mutex_);
  ++compressions_;
  if (const auto it = entries_.find(key); it != entries_.end()) {
    bytes_ -= it->second.charge;
    lru_.erase(it->second.age);
    entries_.erase(it);
  }
  if (charge > max_bytes_) return;
  while (bytes_ + charge > max_bytes_ && !lru_.empty()) {
    const auto old = entries_.find(lru_.back());
    bytes_ -= old->second.charge;
    entries_.erase(old);
    lru_.pop_back();
  }
  lru_.push_front(key);
  entries_.emplace(key, Entry{version, std::move(gzip), charge, lru_.begin()});
  bytes_ += charge;
}

std::size_t GzipCache::bytes() const {
  const std::lock_guard lock(mutex_);
  return bytes_;
}

std::uint64_t GzipCache::compressions() const {
  const std::lock_guard lock(mutex_);
  return compressions_;
}

}  // namespace pageturn::server
