/// `pageturn serve`'s flags and start-up errors: every bad value is refused with
/// InvalidInput naming the flag, before anything listens.

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cli/serve.hpp"
#include "models/core/error.hpp"
#include "server/server.hpp"

namespace pageturn::server {
namespace {

std::string refusal(const std::vector<std::string>& args) {
  try {
    (void)parse_serve_args(args);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(ServeArgs, Defaults) {
  const ServerConfig c = parse_serve_args({});
  EXPECT_EQ(c.port, 8080);
  EXPECT_EQ(c.address, "127.0.0.1");
  EXPECT_EQ(c.web_root, "web");
  EXPECT_TRUE(c.cache_dir.empty());
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_EQ(c.threads, cores);
  EXPECT_EQ(c.workers, cores);
  EXPECT_EQ(c.max_sessions, 10000u);
  EXPECT_EQ(c.max_grid, 128);
  EXPECT_EQ(c.idle_timeout_seconds, 300.0);
  EXPECT_EQ(c.allow_origins.describe(), "own origin and loopback");
}

TEST(ServeArgs, PrecomputeWorkersDefaultToHalfTheCoresWithACacheAndNeedOne) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_EQ(parse_serve_args({}).precompute_workers, 0) << "no cache directory: none";
  EXPECT_EQ(parse_serve_args({"--cache-dir", "/tmp"}).precompute_workers, std::max(1, cores / 2));
  EXPECT_EQ(
      parse_serve_args({"--cache-dir", "/tmp", "--precompute-workers", "0"}).precompute_workers, 0);
  EXPECT_EQ(parse_serve_args({"--cache-dir", "/tmp", "--precompute-workers=3"}).precompute_workers,
            3);
  EXPECT_NE(refusal({"--precompute-workers", "1"}).find("--precompute-workers"), std::string::npos);
  EXPECT_NE(
      refusal({"--cache-dir", "/tmp", "--precompute-workers", "-1"}).find("--precompute-workers"),
      std::string::npos);
  EXPECT_NE(
      refusal({"--cache-dir", "/tmp", "--precompute-workers", "x"}).find("--precompute-workers"),
      std::string::npos);
  EXPECT_NE(
      refusal({"--cache-dir", "/tmp", "--precompute-workers", "65"}).find("--precompute-workers"),
      std::string::npos);
}

TEST(ServeArgs, Values) {
  const ServerConfig c = parse_serve_args({"--port", "0", "--address", "0.0.0.0", "--threads=3",
                                           "--max-sessions", "5", "--max-grid", "32", "--log-level",
                                           "error", "--web-root", "/tmp", "--idle-timeout", "30"});
  EXPECT_EQ(c.idle_timeout_seconds, 30.0);
  EXPECT_EQ(c.port, 0);
  EXPECT_EQ(c.address, "0.0.0.0");
  EXPECT_EQ(c.threads, 3);
  EXPECT_EQ(c.max_sessions, 5u);
  EXPECT_EQ(c.max_grid, 32);
  EXPECT_EQ(c.web_root, "/tmp");
  (void)parse_serve_args({"--log-level", "info"});
  const ServerConfig listed =
      parse_serve_args({"--allow-origin", "https://Embed.example:443,http://localhost:5173,null"});
  EXPECT_EQ(listed.allow_origins.describe(), "https://embed.example,http://localhost:5173,null");
  EXPECT_TRUE(listed.allow_origins.allowed("https://embed.example", "127.0.0.1:8080"));
  EXPECT_FALSE(listed.allow_origins.allowed("http://127.0.0.1:8080", "127.0.0.1:8080"));
  EXPECT_TRUE(parse_serve_args({"--allow-origin=*"}).allow_origins.any());
}

TEST(ServeArgs, BadValuesNameTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--port", "65536"}, "--port"},
      {{"--port", "http"}, "--port"},
      {{"--threads", "0"}, "--threads"},
      {{"--workers", "-1"}, "--workers"},
      {{"--max-sessions", "0"}, "--max-sessions"},
      {{"--max-grid", "1"}, "--max-grid"},
      {{"--max-grid", "100000"}, "--max-grid"},
      {{"--log-level", "loud"}, "--log-level"},
      {{"--idle-timeout", "0"}, "--idle-timeout"},
      {{"--idle-timeout", "soon"}, "--idle-timeout"},
      {{"--cache-dir", "/no/such/dir"}, "--cache-dir"},
      {{"--frobnicate", "1"}, "frobnicate"},
      {{"--port"}, "--port"},
      {{"--allow-origin", "https://embed.example/"}, "--allow-origin"},
      {{"--allow-origin", "https://embed.example/app"}, "--allow-origin"},
      {{"--allow-origin", "embed.example"}, "--allow-origin"},
      {{"--allow-origin", "ftp://embed.example"}, "--allow-origin"},
      {{"--allow-origin", "https://embed.example:70000"}, "--allow-origin"},
      {{"--allow-origin", "https://a.example,,https://b.example"}, "--allow-origin"},
      {{"--allow-origin", "*,https://a.example"}, "--allow-origin"},
      {{"--allow-origin", ""}, "--allow-origin"},
      {{"--allow-origin"}, "--allow-origin"},
  };
  for (const auto& [args, flag] : cases) {
    const std::string why = refusal(args);
    EXPECT_NE(why.find(flag), std::string::npos) << args[0] << ": '" << why << "'";
  }
}

TEST(ServeStart, BadAddressWebRootOrBusyPortAreRefused) {
  ServerConfig c;
  c.port = 0;
  c.web_root = "/tmp";
  c.address = "not-an-address";
  EXPECT_THROW(Server{c}, InvalidInput);
  c.address = "127.0.0.1";
  c.web_root = "/no/such/web/root";
  EXPECT_THROW(Server{c}, InvalidInput);
  c.web_root = "/tmp";
  Server first(c);
  c.port = first.port();
  EXPECT_THROW(Server{c}, InvalidInput);  // the port is taken
}

}  // namespace
}  // namespace pageturn::server
