/// The origin allow-list without a server: parsing an origin, the list of
/// --allow-origin and its errors, and which Origin headers each policy lets in.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "models/core/error.hpp"
#include "server/origins.hpp"

namespace pageturn::server {
namespace {

std::string refusal(const std::string& list) {
  try {
    (void)OriginPolicy::parse(list);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(ParseOrigin, NormalizesSchemeHostAndPort) {
  EXPECT_EQ(parse_origin("https://Embed.Example.COM"), (Origin{"https", "embed.example.com", 443}));
  EXPECT_EQ(parse_origin("HTTP://a.b:8080"), (Origin{"http", "a.b", 8080}));
  EXPECT_EQ(parse_origin("http://a.b:80"), parse_origin("http://a.b"));
  EXPECT_EQ(parse_origin("https://a.b:443"), parse_origin("https://a.b"));
  EXPECT_EQ(parse_origin("http://[::1]:3000"), (Origin{"http", "[::1]", 3000}));
  EXPECT_EQ(parse_origin("http://127.0.0.1"), (Origin{"http", "127.0.0.1", 80}));
}

TEST(ParseOrigin, RefusesAnythingButSchemeHostPort) {
  for (const char* bad : {"",
                          "example.com",
                          "//example.com",
                          "ftp://example.com",
                          "ws://example.com",
                          "http://example.com/",
                          "http://example.com/path",
                          "http://example.com:8080/",
                          "http://example.com?q",
                          "http://example.com#f",
                          "http://user@example.com",
                          "http://",
                          "http://:80",
                          "http://example.com:",
                          "http://example.com:0",
                          "http://example.com:65536",
                          "http://example.com:8o",
                          "http://exa mple.com",
                          "http://[::1",
                          "http://[zz]",
                          "http://[::1]x",
                          "null",
                          "*"}) {
    std::string why;
    EXPECT_FALSE(parse_origin(bad, &why).has_value()) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
}

TEST(OriginPolicy, ListMatchesExactlyUpToCaseAndDefaultPorts) {
  const auto p = OriginPolicy::parse("https://embed.example.com,http://localhost:5173");
  EXPECT_TRUE(p.allowed("https://embed.example.com", "server.example.com"));
  EXPECT_TRUE(p.allowed("HTTPS://EMBED.example.com", ""));
  EXPECT_TRUE(p.allowed("https://embed.example.com:443", ""));
  EXPECT_TRUE(p.allowed("http://localhost:5173", ""));
  EXPECT_FALSE(p.allowed("http://embed.example.com", ""));        // another scheme
  EXPECT_FALSE(p.allowed("https://embed.example.com:8443", ""));  // another port
  EXPECT_FALSE(p.allowed("https://evil.embed.example.com", ""));
  EXPECT_FALSE(p.allowed("https://embed.example.com.evil", ""));
  EXPECT_FALSE(p.allowed("https://embed.example.com/", ""));  // not an origin
  EXPECT_FALSE(p.allowed("null", ""));
  EXPECT_FALSE(p.allowed("", ""));
  // A list replaces the default: neither other loopback ports nor the own origin.
  EXPECT_FALSE(p.allowed("http://localhost:8080", "localhost:8080"));
  EXPECT_FALSE(p.allowed("https://server.example.com", "server.example.com"));
  EXPECT_FALSE(p.any());
  EXPECT_EQ(p.describe(), "https://embed.example.com,http://localhost:5173");
}

TEST(OriginPolicy, NullOnlyWhenListed) {
  EXPECT_FALSE(OriginPolicy().allowed("null", "localhost"));
  const auto p = OriginPolicy::parse("null, https://a.example");
  EXPECT_TRUE(p.allowed("null", ""));
  EXPECT_TRUE(p.allowed("https://a.example", ""));
  EXPECT_FALSE(p.allowed("Null", ""));
  EXPECT_EQ(p.describe(), "https://a.example,null");
}

TEST(OriginPolicy, DefaultLetsInLoopbackOnAnyPort) {
  const OriginPolicy p;
  for (const char* origin :
       {"http://localhost", "http://localhost:5173", "https://localhost:8443", "http://LOCALHOST:1",
        "http://127.0.0.1:8080", "https://127.0.0.1", "http://[::1]:9000", "http://[::1]"})
    EXPECT_TRUE(p.allowed(origin, "pageturn.example:8080")) << origin;
  for (const char* origin : {"http://127.0.0.2", "http://localhost.evil.example",
                             "http://evil.example", "ftp://localhost", "http://localhost/"})
    EXPECT_FALSE(p.allowed(origin, "pageturn.example:8080")) << origin;
  EXPECT_EQ(p.describe(), "own origin and loopback");
}

TEST(OriginPolicy, DefaultLetsInTheOwnOriginByTheHostHeader) {
  const OriginPolicy p;
  EXPECT_TRUE(p.allowed("http://books.example:8080", "books.example:8080"));
  EXPECT_TRUE(p.allowed("http://Books.Example:8080", "books.example:8080"));
  EXPECT_TRUE(p.allowed("http://books.example", "books.example"));   // 80 both
  EXPECT_TRUE(p.allowed("https://books.example", "books.example"));  // 443 both
  EXPECT_TRUE(p.allowed("https://books.example", "books.example:443"));
  EXPECT_TRUE(p.allowed("http://10.0.0.5:8080", "10.0.0.5:8080"));
  EXPECT_FALSE(p.allowed("http://books.example:8081", "books.example:8080"));
  EXPECT_FALSE(p.allowed("http://books.example:8080", "books.example"));  // Host means :80
  EXPECT_FALSE(p.allowed("http://evil.example:8080", "books.example:8080"));
  EXPECT_FALSE(p.allowed("http://books.example", ""));  // no Host
  EXPECT_FALSE(p.allowed("http://books.example", "books.example/x"));
}

TEST(OriginPolicy, StarLetsInEveryOrigin) {
  const auto p = OriginPolicy::parse("*");
  EXPECT_TRUE(p.any());
  EXPECT_TRUE(p.allowed("https://anyone.example", ""));
  EXPECT_TRUE(p.allowed("null", ""));
  EXPECT_EQ(p.describe(), "*");
}

TEST(OriginPolicy, BadListsNameTheFlag) {
  for (const char* bad :
       {"", ",", "https://a.example,", "https://a.example,,https://b.example", "a.example",
        "https://a.example/", "https://a.example/app", "ftp://a.example", "https://a.example:0",
        "*,https://a.example", "https://a.example,*", "https://a.example:99999", "https://"}) {
    const std::string why = refusal(bad);
    EXPECT_NE(why.find("--allow-origin"), std::string::npos) << "'" << bad << "': " << why;
  }
  EXPECT_NE(refusal("https://a.example/").find("'https://a.example/'"), std::string::npos);
  EXPECT_NE(refusal("https://a.example/").find("path"), std::string::npos);
  EXPECT_EQ(refusal(" https://a.example , http://b.example:81 "), "");
}

}  // namespace
TEST(LoopbackHost, OnlyThisMachinesOwnNamesWithOrWithoutAPort) {
  for (const char* host :
       {"localhost", "localhost:8080", "LOCALHOST:1", "localhost.", "app.localhost:3000",
        "127.0.0.1", "127.0.0.1:8080", "127.1.2.3:9", "[::1]", "[::1]:8080"})
    EXPECT_TRUE(loopback_host(host)) << host;
  // Another site's name (a rebinding attack's), a look-alike, an empty or
  // malformed Host, other addresses.
  for (const char* host :
       {"", "evil.example", "evil.example:8080", "localhost.evil.example", "notlocalhost",
        "127.0.0.1.evil.example", "127.0.0.256", "127.0.0", "127.0.0.1:", "127.0.0.1:port",
        "localhost:123456", "[::2]", "[::1]x", "[::1", "10.0.0.1", "0.0.0.0:8080", "192.168.1.2"})
    EXPECT_FALSE(loopback_host(host)) << host;
  EXPECT_TRUE(loopback_address("127.0.0.1"));
  EXPECT_TRUE(loopback_address("::1"));
  EXPECT_TRUE(loopback_address("localhost"));
  EXPECT_FALSE(loopback_address("0.0.0.0"));
  EXPECT_FALSE(loopback_address("192.168.1.2"));
}

TEST(OriginPolicy, FrameAncestorsAreTheOriginsThatMayUseTheServer) {
  EXPECT_EQ(OriginPolicy().frame_ancestors(),
            "'self' http://localhost:* http://127.0.0.1:* http://[::1]:* https://localhost:* "
            "https://127.0.0.1:* https://[::1]:*");
  EXPECT_EQ(
      OriginPolicy::parse("https://Books.Example, http://a.example:8080,null").frame_ancestors(),
      "'self' https://books.example http://a.example:8080");
  EXPECT_EQ(OriginPolicy::parse("*").frame_ancestors(), "*");
}

}  // namespace pageturn::server
