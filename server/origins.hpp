#pragma once
/// @file Which browser origins may use the server: the one allow-list of
/// `--allow-origin`, which decides both the CORS headers of static files and
/// whether /ws accepts an upgrade (docs/architecture.md, "Origins"). No Beast
/// here, so that the rules are unit-tested without the server.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pageturn::server {

/// An origin as a browser serializes it (RFC 6454), normalized: scheme and host
/// in lower case, the port explicit (80 for http, 443 for https when absent).
struct Origin {
  std::string scheme;  ///< "http" or "https"
  std::string host;    ///< a name, an IPv4 address or a bracketed IPv6 address
  int port = 0;
  bool operator==(const Origin&) const = default;
};

/// Parses exactly "scheme://host[:port]": scheme http or https (any case), a host
/// of letters, digits, '-', '_' and '.' or a bracketed IPv6 address, a port of
/// 1 to 65535, and nothing after it (no path, not even "/"; no user info). On
/// failure returns nullopt and, when @p why is given, says what is wrong.
std::optional<Origin> parse_origin(std::string_view text, std::string* why = nullptr);

/// The allow-list. The default (no --allow-origin) lets in the server's own
/// origin (an Origin whose host and port are the request's Host header's) and
/// loopback pages (http or https on localhost, 127.0.0.1 or [::1], any port). A
/// list replaces the default: only its origins, and "null" only when listed.
/// "*" lets in any origin, for public, read-only deployments.
class OriginPolicy {
 public:
  OriginPolicy() = default;
  /// The value of --allow-origin: "*" alone, or comma-separated entries, each an
  /// origin as parse_origin() takes it or the literal "null"; spaces around an
  /// entry are ignored. @throws InvalidInput naming --allow-origin.
  static OriginPolicy parse(std::string_view list);

  /// Whether a page of @p origin (an Origin header's value) may use the server;
  /// @p host is the request's Host header (empty when it had none).
  bool allowed(std::string_view origin, std::string_view host) const;
  /// True for "*": responses say `Access-Control-Allow-Origin: *`.
  bool any() const { return mode_ == Mode::any; }
  /// The sources of a `Content-Security-Policy: frame-ancestors` that lets the
  /// same pages frame the server's HTML as may use it: "*"; or 'self' and the
  /// listed origins; or, by default, 'self' and loopback pages on any port.
  std::string frame_ancestors() const;
  /// For the start-up log: "own origin and loopback", "*" or the list.
  std::string describe() const;

 private:
  enum class Mode { defaults, list, any };
  Mode mode_ = Mode::defaults;
  std::vector<Origin> origins_;
  bool null_ = false;  ///< "null" listed (sandboxed frames, file: pages)
};

/// Whether @p address (the address the server listens on) is a loopback one:
/// 127.0.0.0/8, ::1 or "localhost".
bool loopback_address(std::string_view address);

/// Whether @p host, a request's Host header, names this machine's loopback:
/// localhost, a name under .localhost, 127.0.0.0/8 or [::1], with or without a
/// port. A server bound to loopback answers only such Hosts, so that a page of
/// another site whose name resolves to 127.0.0.1 (DNS rebinding) cannot read
/// it: a browser sends that site's name as the Host.
bool loopback_host(std::string_view host);

/// Whether a server bound to loopback answers a request with Host @p host:
/// a loopback_host(), or one whose name (the port aside, any case) is in
/// @p allowed, or any when @p allowed holds "*".
bool host_allowed(std::string_view host, const std::vector<std::string>& allowed);

/// Parses --allow-host: "*" or comma-separated host names (letters, digits,
/// '-', '.'). @throws InvalidInput naming --allow-host.
std::vector<std::string> parse_allow_hosts(std::string_view list);

}  // namespace pageturn::server
