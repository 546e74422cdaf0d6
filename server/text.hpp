#pragma once
/// @file Small ASCII helpers for header values and paths (no locale: HTTP
/// tokens, hosts and file extensions are ASCII).

#include <algorithm>
#include <string>
#include <string_view>

namespace pageturn::server {

/// @p s with A–Z turned to a–z.
inline std::string ascii_lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) {
    return c >= 'A' && c <= 'Z' ? static_cast<char>(c + 32) : static_cast<char>(c);
  });
  return out;
}

}  // namespace pageturn::server
