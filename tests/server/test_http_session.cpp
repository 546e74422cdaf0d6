/// The HTTP side of the server over loopback, in-process on an ephemeral port:
/// the origin allow-list (CORS on static files, preflights, the /ws upgrade),
/// ETag and If-None-Match, gzip of text, and the headers of every response; and
/// `pageturn serve --allow-origin` as the real binary.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "protocol/messages.hpp"
#include "server/origins.hpp"
#include "server/server.hpp"
#include "tests/server/client.hpp"

namespace pageturn {
namespace {

namespace fs = std::filesystem;
using server::OriginPolicy;
using test::HttpReply;

/// The value of header @p name in @p reply (case-insensitive), nullopt if absent.
std::optional<std::string> header(const HttpReply& reply, std::string name) {
  const auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  name = lower(name) + ":";
  std::istringstream lines(reply.head);
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (lower(line.substr(0, name.size())) != name) continue;
    std::string value = line.substr(name.size());
    value.erase(0, value.find_first_not_of(' '));
    return value;
  }
  return std::nullopt;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A scratch web root: text worth compressing, tiny text, a binary image.
struct Site {
  fs::path root;
  Site() {
    root = fs::temp_directory_path() / ("pageturn-http-test-" + std::to_string(getpid()));
    fs::remove_all(root);
    fs::create_directories(root / "demo");
    std::string js;
    for (int k = 0; k < 1500; ++k)
      js += "export function turn" + std::to_string(k) + "(page) { return page + " +
            std::to_string(k) + "; }\n";
    write("app.mjs", js);
    write("index.html", "<!doctype html><title>book</title>" + std::string(2000, ' ') + "<p>x");
    write("demo/manifest.json", R"({"pages":[)" + std::string(3000, ' ') + "]}");
    write("tiny.txt", "hi");
    std::string png = "\x89PNG\r\n\x1a\n";
    for (int k = 0; k < 5000; ++k) png += static_cast<char>((k * 7919) % 251);
    write("p.png", png);
  }
  ~Site() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  void write(const std::string& name, const std::string& bytes) const {
    fs::create_directories((root / name).parent_path());
    std::ofstream(root / name, std::ios::binary) << bytes;
  }
  std::string bytes(const std::string& name) const { return read_file(root / name); }
};

class Http : public ::testing::Test {
 protected:
  void SetUp() override { start(OriginPolicy()); }
  void TearDown() override {
    if (server) server->stop();
  }
  void start(const OriginPolicy& origins) {
    if (server) server->stop();
    server.reset();
    server::ServerConfig config;
    config.port = 0;
    config.web_root = site.root;
    config.threads = 2;
    config.workers = 1;
    config.max_sessions = 16;
    config.allow_origins = origins;
    config.allow_hosts = {"books.example"};  // the own-origin test's Host
    config.max_http_connections = max_http_connections;
    config.http_connection_max_seconds = http_connection_max_seconds;
    server = std::make_unique<server::Server>(config);
    server->start();
    port = server->port();
  }
  /// @p method @p target with @p headers ("Name: value" lines), Host
  /// 127.0.0.1:port and Connection: close unless given.
  HttpReply request(const std::string& method, const std::string& target,
                    const std::vector<std::string>& headers = {}) const {
    std::string raw = method + " " + target + " HTTP/1.1\r\n";
    bool host = false, connection = false;
    for (const auto& h : headers) {
      raw += h + "\r\n";
      host = host || h.rfind("Host:", 0) == 0;
      connection = connection || h.rfind("Connection:", 0) == 0;
    }
    if (!host) raw += "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
    if (!connection) raw += "Connection: close\r\n";
    return test::http_raw(port, raw + "\r\n");
  }
  /// A raw WebSocket upgrade of /ws; the server answers it and, when it
  /// refuses, closes.
  HttpReply upgrade(const std::string& origin) const {
    return request("GET", "/ws",
                   {"Upgrade: websocket", "Connection: Upgrade", "Sec-WebSocket-Version: 13",
                    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==", "Origin: " + origin});
  }
  /// Opens a session with @p origin (none when empty) and checks it works.
  void expect_session(const std::string& origin) const {
    test::WsClient c;
    c.connect(port, "/ws", 0, origin);
    c.send_text(R"({"type":"hello"})");
    const auto m = c.read();
    ASSERT_TRUE(m.has_value()) << origin;
    EXPECT_TRUE(std::holds_alternative<protocol::Ready>(protocol::parse_server_message(m->data)))
        << m->data;
  }
  std::string metrics() const { return test::http_get(port, "/metrics").body; }

  Site site;
  std::unique_ptr<server::Server> server;
  unsigned short port = 0;
  std::size_t max_http_connections = 1024;
  double http_connection_max_seconds = 300;
};

/// A TCP connection to 127.0.0.1:@p port that reads with a 2 s timeout; -1
/// when it cannot connect.
int raw_connect(unsigned short port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  timeval tv{2, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

/// What @p fd reads until @p until appears, the peer closes (then @p closed is
/// set) or 2 s pass.
std::string read_until(int fd, const std::string& until, bool* closed = nullptr) {
  std::string got;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n == 0 && closed) *closed = true;
    if (n <= 0) return got;
    got.append(buf, static_cast<std::size_t>(n));
    if (!until.empty() && got.find(until) != std::string::npos) return got;
  }
}

// ---------------------------------------------------------------- CORS

TEST_F(Http, CorsAllowOriginForAllowedOriginsOnly) {
  // The default: loopback pages and the server's own origin.
  for (const char* origin : {"http://localhost:5173", "https://127.0.0.1:8443", "http://[::1]"}) {
    const auto r = request("GET", "/app.mjs", {std::string("Origin: ") + origin});
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(header(r, "Access-Control-Allow-Origin"), origin) << r.head;
    EXPECT_NE(header(r, "Vary").value_or("").find("Origin"), std::string::npos) << r.head;
  }
  const auto own =
      request("GET", "/app.mjs", {"Host: books.example:8080", "Origin: http://books.example:8080"});
  EXPECT_EQ(header(own, "Access-Control-Allow-Origin"), "http://books.example:8080") << own.head;
  for (const char* origin : {"https://evil.example", "null", "http://localhost:5173/"}) {
    const auto r = request("GET", "/app.mjs", {std::string("Origin: ") + origin});
    EXPECT_EQ(r.status, 200) << origin;  // served; the browser keeps it from the page
    EXPECT_FALSE(header(r, "Access-Control-Allow-Origin").has_value()) << origin << r.head;
    EXPECT_NE(header(r, "Vary").value_or("").find("Origin"), std::string::npos) << r.head;
  }
  const auto none = request("GET", "/p.png");
  EXPECT_FALSE(header(none, "Access-Control-Allow-Origin").has_value());
  EXPECT_EQ(header(none, "Vary"), "Origin");
  // Static files only: not /metrics or /healthz.
  for (const char* path : {"/metrics", "/healthz"})
    EXPECT_FALSE(header(request("GET", path, {"Origin: http://localhost:5173"}),
                        "Access-Control-Allow-Origin")
                     .has_value())
        << path;

  // A list replaces the default.
  start(OriginPolicy::parse("https://embed.example"));
  EXPECT_EQ(header(request("GET", "/app.mjs", {"Origin: https://embed.example"}),
                   "Access-Control-Allow-Origin"),
            "https://embed.example");
  EXPECT_FALSE(header(request("GET", "/app.mjs", {"Origin: http://localhost:5173"}),
                      "Access-Control-Allow-Origin")
                   .has_value());

  // "*": any origin, and the same response without one.
  start(OriginPolicy::parse("*"));
  EXPECT_EQ(header(request("GET", "/app.mjs", {"Origin: https://anyone.example"}),
                   "Access-Control-Allow-Origin"),
            "*");
  EXPECT_EQ(header(request("GET", "/p.png"), "Access-Control-Allow-Origin"), "*");
}

TEST_F(Http, PreflightForStaticPaths) {
  const auto ok = request("OPTIONS", "/app.mjs",
                          {"Origin: http://localhost:5173", "Access-Control-Request-Method: GET",
                           "Access-Control-Request-Headers: if-none-match, x-evil"});
  EXPECT_EQ(ok.status, 204) << ok.head;
  EXPECT_EQ(header(ok, "Access-Control-Allow-Origin"), "http://localhost:5173");
  EXPECT_EQ(header(ok, "Access-Control-Allow-Methods"), "GET, HEAD");
  const std::string allowed = header(ok, "Access-Control-Allow-Headers").value_or("");
  EXPECT_NE(allowed.find("If-None-Match"), std::string::npos) << allowed;
  EXPECT_EQ(allowed.find("x-evil"), std::string::npos) << "a requested header was echoed";
  EXPECT_TRUE(header(ok, "Access-Control-Max-Age").has_value());
  EXPECT_TRUE(ok.body.empty());

  const auto refused =
      request("OPTIONS", "/app.mjs",
              {"Origin: https://evil.example", "Access-Control-Request-Method: GET"});
  EXPECT_EQ(refused.status, 403);
  EXPECT_FALSE(header(refused, "Access-Control-Allow-Origin").has_value());
  EXPECT_FALSE(header(refused, "Access-Control-Allow-Methods").has_value());
  EXPECT_NE(metrics().find("pageturn_origin_refused_total{kind=\"preflight\"} 1\n"),
            std::string::npos);

  // Not a preflight (no Origin), or not a static path: the methods are GET and HEAD.
  const auto plain = request("OPTIONS", "/app.mjs");
  EXPECT_EQ(plain.status, 405);
  EXPECT_EQ(header(plain, "Allow"), "GET, HEAD");
  EXPECT_EQ(request("OPTIONS", "/metrics",
                    {"Origin: http://localhost:5173", "Access-Control-Request-Method: GET"})
                .status,
            405);
  EXPECT_EQ(request("OPTIONS", "/missing.js",
                    {"Origin: http://localhost:5173", "Access-Control-Request-Method: GET"})
                .status,
            404);
  EXPECT_EQ(request("POST", "/app.mjs", {"Origin: http://localhost:5173"}).status, 405);
}

// ---------------------------------------------------------------- the upgrade

TEST_F(Http, WebSocketUpgradeRefusesOriginsNotAllowed) {
  const auto refused = upgrade("https://evil.example");
  EXPECT_EQ(refused.status, 403) << refused.head;
  EXPECT_EQ(header(refused, "Upgrade"), std::nullopt);
  EXPECT_NE(refused.body.find("--allow-origin"), std::string::npos) << refused.body;
  EXPECT_EQ(upgrade("null").status, 403);
  EXPECT_NE(metrics().find("pageturn_origin_refused_total{kind=\"websocket\"} 2\n"),
            std::string::npos)
      << metrics();
  test::WsClient evil;
  EXPECT_ANY_THROW(evil.connect(port, "/ws", 0, "https://evil.example"));

  expect_session("http://localhost:5173");  // loopback
  expect_session("");                       // no Origin: not a browser

  start(OriginPolicy::parse("https://embed.example"));
  expect_session("https://embed.example");
  expect_session("");
  EXPECT_EQ(upgrade("http://localhost:5173").status, 403);
  EXPECT_EQ(upgrade("https://embed.example.evil").status, 403);
}

// ---------------------------------------------------------------- validators

TEST_F(Http, EtagAndIfNoneMatchAnswer304) {
  const auto first = request("GET", "/p.png");
  ASSERT_EQ(first.status, 200);
  const std::string tag = header(first, "ETag").value_or("");
  ASSERT_FALSE(tag.empty()) << first.head;
  EXPECT_EQ(tag.front(), '"') << "a strong ETag";
  EXPECT_EQ(header(first, "Cache-Control"), "no-cache");
  EXPECT_EQ(request("GET", "/p.png").body, site.bytes("p.png"));
  EXPECT_EQ(header(request("GET", "/p.png"), "ETag"), tag);

  for (const std::string& inm : {tag, "W/" + tag, "\"other\", " + tag, std::string("*")}) {
    const auto r = request("GET", "/p.png", {"If-None-Match: " + inm});
    EXPECT_EQ(r.status, 304) << inm;
    EXPECT_TRUE(r.body.empty());
    EXPECT_EQ(header(r, "ETag"), tag);
    EXPECT_EQ(header(r, "Cache-Control"), "no-cache");
  }
  EXPECT_EQ(request("HEAD", "/p.png", {"If-None-Match: " + tag}).status, 304);
  EXPECT_EQ(request("GET", "/p.png", {"If-None-Match: \"other\""}).status, 200);

  // A changed file has another tag: the old one gets the new bytes.
  site.write("p.png", site.bytes("p.png") + "more");
  fs::last_write_time(site.root / "p.png",
                      fs::last_write_time(site.root / "p.png") + std::chrono::seconds(3));
  const auto changed = request("GET", "/p.png", {"If-None-Match: " + tag});
  EXPECT_EQ(changed.status, 200);
  EXPECT_NE(header(changed, "ETag"), tag);
  EXPECT_EQ(changed.body, site.bytes("p.png"));

  // The gzip representation has its own tag, and revalidates with it.
  const auto gz = request("GET", "/app.mjs", {"Accept-Encoding: gzip"});
  const auto plain = request("GET", "/app.mjs");
  const std::string gz_tag = header(gz, "ETag").value_or("");
  ASSERT_FALSE(gz_tag.empty());
  EXPECT_NE(gz_tag, header(plain, "ETag").value_or(""));
  EXPECT_EQ(
      request("GET", "/app.mjs", {"Accept-Encoding: gzip", "If-None-Match: " + gz_tag}).status,
      304);
  EXPECT_EQ(request("GET", "/app.mjs", {"If-None-Match: " + gz_tag}).status, 200);
}

TEST_F(Http, AContentNamedFileIsCachedForAYearAndOthersRevalidate) {
  site.write("dist/book.0123abcdef.js", "export const v = 1;\n");
  site.write("dist/book.js", "export const v = 1;\n");
  for (const char* encoding : {"identity", "gzip"}) {
    const auto named =
        request("GET", "/dist/book.0123abcdef.js", {std::string("Accept-Encoding: ") + encoding});
    ASSERT_EQ(named.status, 200) << named.head;
    EXPECT_EQ(header(named, "Cache-Control"), "public, max-age=31536000, immutable");
    EXPECT_TRUE(header(named, "ETag").has_value());
    const auto plain =
        request("GET", "/dist/book.js", {std::string("Accept-Encoding: ") + encoding});
    EXPECT_EQ(header(plain, "Cache-Control"), "no-cache");
  }
  const auto tag = header(request("GET", "/dist/book.0123abcdef.js"), "ETag").value_or("");
  const auto again = request("GET", "/dist/book.0123abcdef.js", {"If-None-Match: " + tag});
  EXPECT_EQ(again.status, 304);
  EXPECT_EQ(header(again, "Cache-Control"), "public, max-age=31536000, immutable");
}

// ---------------------------------------------------------------- gzip

TEST_F(Http, TextIsSentGzippedToClientsThatTakeIt) {
  for (const char* name : {"app.mjs", "index.html", "demo/manifest.json"}) {
    SCOPED_TRACE(name);
    const std::string want = site.bytes(name);
    const auto r = request("GET", std::string("/") + name, {"Accept-Encoding: gzip, deflate, br"});
    ASSERT_EQ(r.status, 200);
    EXPECT_EQ(header(r, "Content-Encoding"), "gzip") << r.head;
    EXPECT_EQ(header(r, "Vary"), "Origin, Accept-Encoding");
    EXPECT_EQ(header(r, "Content-Length"), std::to_string(r.body.size()));
    EXPECT_LT(r.body.size(), want.size());
    EXPECT_EQ(test::gunzip(r.body), want);
    EXPECT_EQ(header(r, "Cache-Control"), "no-cache");
    // HEAD: the same headers, no body.
    const auto h = request("HEAD", std::string("/") + name, {"Accept-Encoding: gzip"});
    EXPECT_EQ(header(h, "Content-Encoding"), "gzip");
    EXPECT_EQ(header(h, "Content-Length"), std::to_string(r.body.size()));
    EXPECT_EQ(header(h, "ETag"), header(r, "ETag"));
    EXPECT_TRUE(h.body.empty());
    // Again: the same bytes (from the cache).
    EXPECT_EQ(request("GET", std::string("/") + name, {"Accept-Encoding: gzip"}).body, r.body);
    // Without gzip, or with gzip refused: the bytes as they are.
    for (const std::vector<std::string>& h2 : {std::vector<std::string>{},
                                               {"Accept-Encoding: identity"},
                                               {"Accept-Encoding: gzip;q=0"}}) {
      const auto p = request("GET", std::string("/") + name, h2);
      EXPECT_FALSE(header(p, "Content-Encoding").has_value());
      EXPECT_EQ(header(p, "Vary"), "Origin, Accept-Encoding");
      EXPECT_EQ(p.body, want);
    }
  }
  // A binary file, and text that would not get smaller, are sent as they are.
  for (const char* name : {"p.png", "tiny.txt"}) {
    const auto r = request("GET", std::string("/") + name, {"Accept-Encoding: gzip"});
    EXPECT_FALSE(header(r, "Content-Encoding").has_value()) << name;
    EXPECT_EQ(r.body, site.bytes(name)) << name;
  }
}

// ---------------------------------------------------------------- every response

TEST_F(Http, BoundToLoopbackOnlyLoopbackAndAllowedHostsAreAnswered) {
  // A page of another site whose name resolves to 127.0.0.1 (DNS rebinding)
  // sends that name as the Host: refused, WebSocket and /metrics included.
  for (const char* path : {"/app.mjs", "/metrics", "/healthz"}) {
    const auto r = request("GET", path, {"Host: rebind.evil.example:8080"});
    EXPECT_EQ(r.status, 421) << path << r.head;
    EXPECT_EQ(r.body.find("pageturn_"), std::string::npos) << path;
  }
  EXPECT_EQ(request("GET", "/app.mjs", {"Host: localhost"}).status, 200);
  EXPECT_EQ(request("GET", "/app.mjs", {"Host: [::1]:8080"}).status, 200);
  EXPECT_EQ(request("GET", "/app.mjs", {"Host: Books.Example:443"}).status, 200);  // --allow-host
  const auto metrics = request("GET", "/metrics");
  EXPECT_NE(metrics.body.find("pageturn_host_refused_total 3"), std::string::npos) << metrics.body;
}

TEST_F(Http, HtmlMayBeFramedOnlyByThePagesThatMayUseTheServer) {
  const auto html = request("GET", "/index.html");
  EXPECT_EQ(header(html, "Content-Security-Policy").value_or(""),
            "frame-ancestors " + OriginPolicy().frame_ancestors())
      << html.head;
  EXPECT_FALSE(header(request("GET", "/app.mjs"), "Content-Security-Policy").has_value());
  start(OriginPolicy::parse("https://books.example"));
  EXPECT_EQ(header(request("GET", "/index.html"), "Content-Security-Policy").value_or(""),
            "frame-ancestors 'self' https://books.example");
}

TEST_F(Http, PlainConnectionsPastTheCapAreClosedAtAcceptAndOthersServed) {
  max_http_connections = 2;
  start(OriginPolicy());
  // Two connections that send nothing hold the two places.
  const int a = raw_connect(port), b = raw_connect(port);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // both accepted
  const int c = raw_connect(port);
  ASSERT_GE(c, 0);
  bool closed = false;
  const std::string nothing = read_until(c, "", &closed);
  EXPECT_TRUE(closed) << "the third connection was not closed";
  EXPECT_TRUE(nothing.empty());
  ::close(c);
  ::close(a);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // a's place freed
  EXPECT_EQ(request("GET", "/app.mjs").status, 200);
  ::close(b);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_NE(metrics().find("pageturn_http_refused_total 1"), std::string::npos) << metrics();
}

TEST_F(Http, AKeepAliveConnectionClosesAfterItsMaximumAge) {
  http_connection_max_seconds = 0.3;
  start(OriginPolicy());
  const int fd = raw_connect(port);
  ASSERT_GE(fd, 0);
  const std::string head = "HEAD /app.mjs HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(::send(fd, head.data(), head.size(), 0), static_cast<ssize_t>(head.size()));
  const std::string first = read_until(fd, "\r\n\r\n");
  EXPECT_NE(first.find("200 OK"), std::string::npos) << first;
  EXPECT_EQ(first.find("Connection: close"), std::string::npos) << first;
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_EQ(::send(fd, head.data(), head.size(), 0), static_cast<ssize_t>(head.size()));
  bool closed = false;
  const std::string second = read_until(fd, "", &closed);
  EXPECT_NE(second.find("200 OK"), std::string::npos) << second;
  EXPECT_NE(second.find("Connection: close"), std::string::npos) << second;
  EXPECT_TRUE(closed);
  ::close(fd);
}

TEST_F(Http, NosniffOnEveryResponse) {
  std::vector<HttpReply> replies{
      request("GET", "/"),
      request("GET", "/app.mjs", {"Accept-Encoding: gzip"}),
      request("HEAD", "/p.png"),
      request("GET", "/p.png", {"If-None-Match: *"}),
      request("GET", "/missing"),
      request("GET", "/../secret"),
      request("GET", "/%zz"),
      request("GET", "/healthz"),
      request("GET", "/metrics"),
      request("DELETE", "/"),
      request("OPTIONS", "/app.mjs",
              {"Origin: http://localhost:1", "Access-Control-Request-Method: GET"}),
      request("OPTIONS", "/app.mjs",
              {"Origin: http://x.example", "Access-Control-Request-Method: GET"}),
      upgrade("https://evil.example"),
      request("GET", "/elsewhere", {"Upgrade: websocket", "Connection: Upgrade, close"}),
      request("GET", "/" + std::string(9000, 'a')),
  };
  for (const auto& r : replies) {
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(header(r, "X-Content-Type-Options"), "nosniff") << r.head;
  }
}

// ---------------------------------------------------------------- the real binary

TEST(ServeAllowOrigin, TheFlagGovernsTheRealServer) {
  test::ServeProcess proc({"--web-root", test::source_dir() + "/web", "--log-level", "warn",
                           "--allow-origin", "https://embed.example, http://localhost:5173"});
  const auto raw = [&](const std::string& origin) {
    return test::http_raw(proc.port(),
                          "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                          "Connection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                          "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nOrigin: " +
                              origin + "\r\n\r\n");
  };
  EXPECT_EQ(raw("http://localhost:8080").status, 403);
  for (const char* origin : {"https://embed.example", "http://localhost:5173", ""}) {
    test::WsClient c;
    c.connect(proc.port(), "/ws", 0, origin);
    c.send_text(R"({"type":"hello"})");
    EXPECT_TRUE(c.read().has_value()) << origin;
  }
  const auto page = test::http_raw(proc.port(),
                                   "GET /index.html HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                   "Origin: https://embed.example\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(header(page, "Access-Control-Allow-Origin"), "https://embed.example");
}

TEST(ServeAllowOrigin, BadListExitsWithStatus2NamingTheFlag) {
  const fs::path err =
      fs::temp_directory_path() / ("pageturn-allow-origin-" + std::to_string(getpid()) + ".err");
  const std::string cmd = test::binary_dir() +
                          "/pageturn serve --port 0 --allow-origin https://embed.example/ 2>" +
                          err.string() + " >/dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string message = read_file(err);
  fs::remove(err);
  EXPECT_NE(message.find("--allow-origin"), std::string::npos) << message;
  EXPECT_NE(message.find("https://embed.example/"), std::string::npos) << message;
}

}  // namespace
}  // namespace pageturn
