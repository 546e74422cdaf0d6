#pragma once
/// @file The static files of web/: mapping a request target to a file that is
/// certainly inside the web root, the content type of a file, its validator
/// (ETag), content negotiation of gzip, and the cache of compressed text. No
/// Beast here, so that the rules are unit-tested without the server.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace pageturn::server {

/// What a request target resolved to.
struct Resolved {
  enum class Status { ok, bad_request, forbidden, not_found };
  Status status = Status::not_found;
  std::filesystem::path file;  ///< the canonical path of a regular file when ok
  std::string reason;          ///< why not, for the log and the response body
};

/// The web root and the only way to reach a file under it.
class WebRoot {
 public:
  /// @throws InvalidInput when @p root is not an existing directory.
  explicit WebRoot(const std::filesystem::path& root);

  /// Resolves an origin-form request target ("/a/b.js?x=1"): the query and
  /// fragment are ignored, the path is percent-decoded once, and refused when it
  /// does not start with '/', holds a backslash, a NUL or another control
  /// character, an empty, "." or ".." segment, or a bad percent escape; "/" and
  /// directories map to their index.html. The result is canonicalized and must
  /// still lie inside the (canonical) root, so a symlink leading out is refused.
  Resolved resolve(std::string_view target) const;

  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;  ///< canonical
};

/// The Content-Type for a file name by its extension (application/octet-stream
/// when unknown), e.g. text/javascript for .js and .mjs, application/wasm.
std::string_view mime_type(std::string_view path);

/// One version of a file: what its strong ETag and the gzip cache's key are made of.
struct FileVersion {
  std::uintmax_t size = 0;
  std::int64_t mtime = 0;  ///< last write time in the file clock's ticks
  bool operator==(const FileVersion&) const = default;
};
/// The size and modification time of @p file; nullopt when it cannot be read.
std::optional<FileVersion> file_version(const std::filesystem::path& file);
/// A strong ETag for a version, `"<size>-<mtime>"` in hex; the gzip
/// representation's has "-gz" before the closing quote (another representation,
/// another tag).
std::string make_etag(const FileVersion& version, bool gzip);
/// Whether an If-None-Match value matches @p etag by the weak comparison that
/// header uses (RFC 9110 §13.1.2): "*", or one of its entity tags with or
/// without "W/".
bool etag_matches(std::string_view if_none_match, std::string_view etag);
/// Whether an Accept-Encoding value takes gzip: "gzip", "x-gzip" or "*" with a
/// q-value above 0, unless gzip is given q=0.
bool accepts_gzip(std::string_view accept_encoding);
/// Whether a file is text that is sent gzip-compressed to clients that take it,
/// by extension: html, htm, js, mjs, css, json, map, webmanifest, svg, txt, md.
bool compressible(std::string_view path);
/// Whether a file's name says its content: a dot, then 8 to 64 lowercase hex
/// digits of a content hash, then its extension (`page-turn-book.<hash>.js`,
/// as scripts/bundle names the bundle). Such a file never changes under its
/// name, so it is sent to be cached for a year without revalidation; every
/// other file is revalidated (no-cache, with its ETag).
bool content_named(std::string_view path);

/// The gzip bytes of text files, compressed once per FileVersion and kept up to
/// a total size, the least recently used dropped first. Thread-safe; the
/// compression itself runs outside the lock.
class GzipCache {
 public:
  /// Files larger than this are sent as they are.
  static constexpr std::uintmax_t kMaxFileBytes = 8u << 20;
  explicit GzipCache(std::size_t max_bytes = std::size_t{64} << 20);

  /// The gzip of @p file at @p version, or null when the file is larger than
  /// kMaxFileBytes, cannot be read, changed while read, or does not get smaller.
  std::shared_ptr<const std::string> get(const std::filesystem::path& file,
                                         const FileVersion& version);
  /// Bytes held (compressed data and a small charge per entry).
  std::size_t bytes() const;
  /// How many times a file was compressed (a hit compresses nothing).
  std::uint64_t compressions() const;

 private:
  struct Entry {
    FileVersion version;
    std::shared_ptr<const std::string> gzip;  ///< null: not worth compressing
    std::size_t charge = 0;
    std::list<std::string>::iterator age;  ///< in lru_, most recent first
  };
  void insert(const std::string& key, const FileVersion& version,
              std::shared_ptr<const std::string> gzip);

  std::size_t max_bytes_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;
  std::list<std::string> lru_;
  std::size_t bytes_ = 0;
  std::uint64_t compressions_ = 0;
};

/// @p data (up to 1 GiB) compressed as one gzip member (RFC 1952) at the best
/// compression; empty when zlib fails.
std::string gzip_compress(std::string_view data);

}  // namespace pageturn::server
