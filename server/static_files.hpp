#pragma once
/// @file The static files of web/: mapping a request target to a file that is
/// certainly inside the web root, and the content type of a file. No Beast here,
/// so that the rules are unit-tested without the server.

#include <filesystem>
#include <string>
#include <string_view>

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

}  // namespace pageturn::server
