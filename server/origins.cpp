#include "server/origins.hpp"

#include <algorithm>
#include <cctype>

#include "models/core/error.hpp"
#include "server/text.hpp"

namespace pageturn::server {

namespace {

bool reject(std::string* why, const char* reason) {
  if (why) *why = reason;
  return false;
}

/// "host[:port]" as in an origin or a Host header: @p host in lower case, @p port
/// 0 when absent.
bool parse_authority(std::string_view text, std::string& host, int& port, std::string* why) {
  std::size_t end = 0;  // one past the host
  if (!text.empty() && text.front() == '[') {
    end = text.find(']');
    if (end == std::string_view::npos) return reject(why, "an IPv6 address without its ']'");
    const std::string_view inner = text.substr(1, end - 1);
    if (inner.find(':') == std::string_view::npos ||
        !std::all_of(inner.begin(), inner.end(),
                     [](unsigned char c) { return std::isxdigit(c) || c == ':' || c == '.'; }))
      return reject(why, "a bad IPv6 address");
    ++end;
  } else {
    end = std::min(text.find_first_of(":/?#"), text.size());
    if (end == 0) return reject(why, "no host");
    const std::string_view name = text.substr(0, end);
    if (!std::all_of(name.begin(), name.end(), [](unsigned char c) {
          return std::isalnum(c) || c == '-' || c == '.' || c == '_';
        }))
      return reject(why, "a host of other characters than letters, digits, '-', '_' and '.'");
  }
  host = ascii_lower(text.substr(0, end));
  port = 0;
  if (end == text.size()) return true;
  if (text[end] == '/')
    return reject(why, "a path after the host (not even '/' belongs in an origin)");
  if (text[end] != ':') return reject(why, "something after the host that is not ':port'");
  const std::string_view digits = text.substr(end + 1);
  if (digits.empty() || digits.size() > 5 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return reject(why, digits.find('/') != std::string_view::npos
                           ? "a path after the port (not even '/' belongs in an origin)"
                           : "a port that is not a number");
  port = std::stoi(std::string(digits));
  if (port < 1 || port > 65535) return reject(why, "a port outside 1 to 65535");
  return true;
}

int default_port(std::string_view scheme) { return scheme == "https" ? 443 : 80; }

bool loopback(const Origin& o) {
  return o.host == "localhost" || o.host == "127.0.0.1" || o.host == "[::1]";
}

/// The default's own origin: the Origin's host and port are the Host header's (a
/// Host without a port means the default port of the Origin's scheme).
bool own(const Origin& o, std::string_view host_header) {
  std::string host;
  int port = 0;
  if (!parse_authority(host_header, host, port, nullptr)) return false;
  if (port == 0) port = default_port(o.scheme);
  return host == o.host && port == o.port;
}

std::string serialize(const Origin& o) {
  std::string s = o.scheme;
  s.append("://").append(o.host);
  if (o.port != default_port(o.scheme)) s.append(":").append(std::to_string(o.port));
  return s;
}

}  // namespace

std::optional<Origin> parse_origin(std::string_view text, std::string* why) {
  const auto sep = text.find("://");
  if (sep == std::string_view::npos) {
    reject(why, "no '://'");
    return std::nullopt;
  }
  Origin o;
  o.scheme = ascii_lower(text.substr(0, sep));
  if (o.scheme != "http" && o.scheme != "https") {
    reject(why, "a scheme other than http or https");
    return std::nullopt;
  }
  const std::string_view authority = text.substr(sep + 3);
  if (authority.find('@') != std::string_view::npos) {
    reject(why, "user info ('@')");
    return std::nullopt;
  }
  if (!parse_authority(authority, o.host, o.port, why)) return std::nullopt;
  if (o.port == 0) o.port = default_port(o.scheme);
  return o;
}

OriginPolicy OriginPolicy::parse(std::string_view list) {
  OriginPolicy p;
  p.mode_ = Mode::list;
  const auto trim = [](std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
  };
  if (trim(list) == "*") {
    p.mode_ = Mode::any;
    return p;
  }
  std::size_t start = 0;
  for (;;) {
    const auto comma = std::min(list.find(',', start), list.size());
    const std::string_view entry = trim(list.substr(start, comma - start));
    if (entry.empty())
      fail_input(
          "--allow-origin: an empty entry; expected a comma-separated list of "
          "scheme://host[:port], 'null', or '*' alone");
    if (entry == "*") fail_input("--allow-origin: '*' stands alone, not in a list");
    if (entry == "null") {
      p.null_ = true;
    } else {
      std::string why;
      const auto origin = parse_origin(entry, &why);
      if (!origin) {
        std::string message = "--allow-origin: '";
        message.append(entry).append("' is not an origin (").append(why);
        message += "); expected scheme://host[:port] with scheme http or https";
        fail_input(message);
      }
      p.origins_.push_back(*origin);
    }
    if (comma == list.size()) break;
    start = comma + 1;
  }
  return p;
}

bool OriginPolicy::allowed(std::string_view origin, std::string_view host) const {
  if (mode_ == Mode::any) return true;
  if (origin == "null") return null_;
  const auto o = parse_origin(origin);
  if (!o) return false;
  if (mode_ == Mode::list) return std::find(origins_.begin(), origins_.end(), *o) != origins_.end();
  return loopback(*o) || own(*o, host);
}

std::string OriginPolicy::frame_ancestors() const {
  if (mode_ == Mode::any) return "*";
  std::string out = "'self'";
  if (mode_ == Mode::defaults) {
    for (const char* scheme : {"http", "https"})
      for (const char* host : {"localhost", "127.0.0.1", "[::1]"})
        out.append(" ").append(scheme).append("://").append(host).append(":*");
    return out;
  }
  for (const Origin& o : origins_) out.append(" ").append(serialize(o));
  return out;  // "null" (a sandboxed frame) has no source expression: not listed
}

std::string OriginPolicy::describe() const {
  if (mode_ == Mode::defaults) return "own origin and loopback";
  if (mode_ == Mode::any) return "*";
  std::string out;
  for (const Origin& o : origins_) {
    if (!out.empty()) out += ',';
    out += serialize(o);
  }
  if (null_) out += out.empty() ? "null" : ",null";
  return out;
}

namespace {

bool ipv4_loopback(std::string_view h) {
  // 127.a.b.c, each part 0-255 in decimal digits.
  if (h.substr(0, 4) != "127.") return false;
  int parts = 2, digits = 0, value = 0;  // 127 and the one being read
  for (char c : h.substr(4)) {
    if (c == '.') {
      if (digits == 0) return false;
      ++parts;
      digits = value = 0;
    } else if (c >= '0' && c <= '9' && digits < 3) {
      value = value * 10 + (c - '0');
      if (++digits > 3 || value > 255) return false;
    } else {
      return false;
    }
  }
  return parts == 4 && digits > 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

}  // namespace

bool loopback_address(std::string_view address) {
  const std::string a = lower(address);
  return a == "localhost" || a == "::1" || a == "[::1]" || ipv4_loopback(a);
}

bool loopback_host(std::string_view host) {
  std::string h = lower(host);
  if (h.empty()) return false;
  if (h.front() == '[') {
    const auto close = h.find(']');
    if (close == std::string::npos) return false;
    const std::string rest = h.substr(close + 1);
    if (!rest.empty() && (rest[0] != ':' || rest.size() == 1 ||
                          rest.find_first_not_of("0123456789", 1) != std::string::npos))
      return false;
    return h.substr(0, close + 1) == "[::1]";
  }
  if (const auto colon = h.rfind(':'); colon != std::string::npos) {
    const std::string port = h.substr(colon + 1);
    if (port.empty() || port.size() > 5 ||
        port.find_first_not_of("0123456789") != std::string::npos)
      return false;
    h.resize(colon);
  }
  if (!h.empty() && h.back() == '.') h.pop_back();  // a fully qualified "localhost."
  if (h == "localhost") return true;
  if (h.size() > 10 && h.compare(h.size() - 10, 10, ".localhost") == 0) return true;
  return ipv4_loopback(h);
}

bool host_allowed(std::string_view host, const std::vector<std::string>& allowed) {
  if (loopback_host(host)) return true;
  std::string name = lower(host);
  if (const auto colon = name.rfind(':'); colon != std::string::npos && name.front() != '[')
    name.resize(colon);
  for (const std::string& a : allowed)
    if (a == "*" || a == name) return true;
  return false;
}

std::vector<std::string> parse_allow_hosts(std::string_view list) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= list.size()) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    std::string_view item = list.substr(at, comma - at);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    const bool name = !item.empty() && item.size() <= 253 &&
                      item.find_first_not_of(
                          "abcdefghijklmnopqrstuvwxyz"
                          "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-.") == std::string_view::npos;
    if (item != "*" && !name)
      fail_input("--allow-host: expected \"*\" or host names separated by commas, got '" +
                 std::string(item.substr(0, 60)) + "'");
    out.push_back(lower(item));
    at = comma + 1;
  }
  return out;
}

}  // namespace pageturn::server
