/// The web root's rules without a server: what resolves, what is refused, the
/// content types, the ETags and If-None-Match, Accept-Encoding, and the gzip cache.

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "models/core/error.hpp"
#include "server/static_files.hpp"
#include "tests/server/client.hpp"

namespace pageturn::server {
namespace {

namespace fs = std::filesystem;
using S = Resolved::Status;

class WebRootTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("pageturn-webroot-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "www" / "js");
    std::ofstream(dir / "secret") << "x";
    std::ofstream(dir / "www" / "index.html") << "i";
    std::ofstream(dir / "www" / "js" / "a.mjs") << "a";
    std::ofstream(dir / "www" / "js" / "index.html") << "j";
    fs::create_symlink(dir / "secret", dir / "www" / "out");
    fs::create_symlink(dir / "www" / "js" / "a.mjs", dir / "www" / "in.mjs");
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

TEST_F(WebRootTest, ResolvesFilesInsideTheRoot) {
  const WebRoot root(dir / "www");
  const fs::path www = fs::canonical(dir / "www");
  EXPECT_EQ(root.resolve("/").file, www / "index.html");
  EXPECT_EQ(root.resolve("/index.html?x=1#y").file, www / "index.html");
  EXPECT_EQ(root.resolve("/js/a.mjs").file, www / "js" / "a.mjs");
  EXPECT_EQ(root.resolve("/js/%61.mjs").file, www / "js" / "a.mjs");
  EXPECT_EQ(root.resolve("/js/").file, www / "js" / "index.html");
  EXPECT_EQ(root.resolve("/js").file, www / "js" / "index.html");
  EXPECT_EQ(root.resolve("/in.mjs").status, S::ok);  // a symlink that stays inside
}

TEST_F(WebRootTest, RefusesEscapesAndMalformedPaths) {
  const WebRoot root(dir / "www");
  const std::pair<const char*, S> cases[] = {
      {"/../secret", S::forbidden},
      {"/%2e%2e/secret", S::forbidden},
      {"/js/../../secret", S::forbidden},
      {"/js/%2E%2E/%2e%2e/secret", S::forbidden},
      {"/./index.html", S::forbidden},
      {"/..%2fsecret", S::forbidden},
      {"/out", S::forbidden},
      {"/..\\secret", S::bad_request},
      {"/%5csecret", S::bad_request},
      {"/%00", S::bad_request},
      {"/a%0a", S::bad_request},
      {"//secret", S::bad_request},
      {"/%2fsecret", S::bad_request},
      {"secret", S::bad_request},
      {"", S::bad_request},
      {"http://h/x", S::bad_request},
      {"/%", S::bad_request},
      {"/%4", S::bad_request},
      {"/%g0", S::bad_request},
      {"/missing", S::not_found},
  };
  for (const auto& [target, status] : cases) {
    const Resolved r = root.resolve(target);
    EXPECT_EQ(r.status, status) << target << ": " << r.reason;
    EXPECT_TRUE(r.file.empty()) << target;
  }
}

TEST_F(WebRootTest, DotfilesAreNotServedNorSaidToExist) {
  fs::create_directories(dir / "www" / ".git");
  std::ofstream(dir / "www" / ".git" / "config") << "[core]";
  std::ofstream(dir / "www" / ".env") << "SECRET=1";
  std::ofstream(dir / "www" / "js" / ".a.mjs.swp") << "s";
  fs::create_symlink(dir / "www" / ".env", dir / "www" / "env.txt");
  const WebRoot root(dir / "www");
  for (const char* target :
       {"/.env", "/.git/config", "/.git/", "/js/.a.mjs.swp", "/%2eenv", "/env.txt"}) {
    const Resolved r = root.resolve(target);
    EXPECT_EQ(r.status, Resolved::Status::not_found) << target;
  }
  EXPECT_EQ(root.resolve("/js/a.mjs").status, Resolved::Status::ok);
}

TEST_F(WebRootTest, RootMustBeADirectory) {
  EXPECT_THROW(WebRoot(dir / "nope"), InvalidInput);
  EXPECT_THROW(WebRoot(dir / "secret"), InvalidInput);
}

TEST(MimeType, KnownExtensions) {
  EXPECT_EQ(mime_type("a/b.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mime_type("b.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("b.JS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("b.json"), "application/json");
  EXPECT_EQ(mime_type("b.svg"), "image/svg+xml");
  EXPECT_EQ(mime_type("b.wasm"), "application/wasm");
  EXPECT_EQ(mime_type("b.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("b.png"), "image/png");
  EXPECT_EQ(mime_type("b.jpg"), "image/jpeg");
  EXPECT_EQ(mime_type("b.jpeg"), "image/jpeg");
  EXPECT_EQ(mime_type("noext"), "application/octet-stream");
  EXPECT_EQ(mime_type("dir.d/noext"), "application/octet-stream");
  EXPECT_EQ(mime_type("b.exe"), "application/octet-stream");
}

TEST_F(WebRootTest, EtagFollowsSizeAndModificationTime) {
  const fs::path file = dir / "www" / "js" / "a.mjs";
  const auto v1 = file_version(file);
  ASSERT_TRUE(v1.has_value());
  EXPECT_EQ(v1->size, 1u);
  const std::string tag = make_etag(*v1, false);
  EXPECT_EQ(tag.front(), '"');
  EXPECT_EQ(tag.back(), '"');
  EXPECT_EQ(tag.find("W/"), std::string::npos);  // strong
  EXPECT_EQ(make_etag(*v1, false), tag);         // stable
  EXPECT_NE(make_etag(*v1, true), tag);          // gzip is another representation
  EXPECT_EQ(make_etag(*v1, true).back(), '"');
  fs::last_write_time(file, fs::last_write_time(file) + std::chrono::seconds(1));
  EXPECT_NE(make_etag(*file_version(file), false), tag);
  std::ofstream(file) << "ab";
  EXPECT_EQ(file_version(file)->size, 2u);
  EXPECT_FALSE(file_version(dir / "nope").has_value());
}

TEST(EtagMatches, WeakComparisonOverTheList) {
  const std::string tag = "\"1f-abc\"";
  EXPECT_TRUE(etag_matches("\"1f-abc\"", tag));
  EXPECT_TRUE(etag_matches("W/\"1f-abc\"", tag));
  EXPECT_TRUE(etag_matches("\"x\", \"1f-abc\"", tag));
  EXPECT_TRUE(etag_matches(" \"x\",W/\"1f-abc\" ", tag));
  EXPECT_TRUE(etag_matches("*", tag));
  EXPECT_FALSE(etag_matches("\"1f-abc-gz\"", tag));
  EXPECT_FALSE(etag_matches("\"1f-ab\"", tag));
  EXPECT_FALSE(etag_matches("1f-abc", tag));  // not quoted
  EXPECT_FALSE(etag_matches("", tag));
  EXPECT_FALSE(etag_matches("\"1f-abc", tag));
}

TEST(AcceptsGzip, ByCodingAndQValue) {
  EXPECT_TRUE(accepts_gzip("gzip"));
  EXPECT_TRUE(accepts_gzip("gzip, deflate, br, zstd"));
  EXPECT_TRUE(accepts_gzip("br;q=1.0, GZIP;q=0.5"));
  EXPECT_TRUE(accepts_gzip("x-gzip"));
  EXPECT_TRUE(accepts_gzip("*"));
  EXPECT_TRUE(accepts_gzip("identity, *;q=0.1"));
  EXPECT_FALSE(accepts_gzip(""));
  EXPECT_FALSE(accepts_gzip("identity"));
  EXPECT_FALSE(accepts_gzip("br, deflate"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0.000, *"));
  EXPECT_FALSE(accepts_gzip("*;q=0"));
  EXPECT_FALSE(accepts_gzip("gzipped"));
}

TEST(Compressible, TextByExtension) {
  for (const char* p : {"a.html", "a.htm", "a.js", "a.mjs", "a.css", "a.json", "a.svg", "a.txt",
                        "d/A.JS", "a.webmanifest", "a.map"})
    EXPECT_TRUE(compressible(p)) << p;
  for (const char* p : {"a.png", "a.jpg", "a.wasm", "a.woff2", "noext", "d.js/noext", "a.glb"})
    EXPECT_FALSE(compressible(p)) << p;
}

TEST(ContentNamed, ADotThenEightToSixtyFourLowercaseHexDigitsThenTheExtension) {
  for (const char* p :
       {"page-turn-book.3f9a0c1d2e.js", "/dist/a.0123abcd.css", "d/x.y.deadbeef.map",
        "a.0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef.js"})
    EXPECT_TRUE(content_named(p)) << p;
  for (const char* p :
       {"page-turn-book.js", "a.0123abc.js", "a.0123ABCD.js", "a.0123abcg.js", "0123abcd.js",
        ".0123abcd.js", "a.0123abcd", "dist.0123abcd/a.js", "a-0123abcd.js",
        "a.0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef0.js", ""})
    EXPECT_FALSE(content_named(p)) << p;
}

TEST_F(WebRootTest, GzipCacheCompressesOncePerVersionWithinItsBound) {
  const fs::path big = dir / "www" / "big.js";
  std::string text;
  for (int k = 0; k < 2000; ++k)
    text += "export const value" + std::to_string(k) + " = " + std::to_string(k * 7) + ";\n";
  std::ofstream(big, std::ios::binary) << text;
  GzipCache cache(64 * 1024);
  const auto v = *file_version(big);
  const auto gz = cache.get(big, v);
  ASSERT_NE(gz, nullptr);
  EXPECT_LT(gz->size(), text.size() / 3);
  EXPECT_EQ(test::gunzip(*gz), text);
  EXPECT_EQ(cache.get(big, v), gz);  // the same bytes, not compressed again
  EXPECT_EQ(cache.compressions(), 1u);
  EXPECT_GE(cache.bytes(), gz->size());

  // A tiny file does not get smaller: null, and remembered as such.
  const fs::path tiny = dir / "www" / "js" / "a.mjs";
  EXPECT_EQ(cache.get(tiny, *file_version(tiny)), nullptr);
  EXPECT_EQ(cache.get(tiny, *file_version(tiny)), nullptr);
  EXPECT_EQ(cache.compressions(), 2u);

  // A new version is compressed again and replaces the old one.
  std::ofstream(big, std::ios::binary | std::ios::app) << "// more\n";
  fs::last_write_time(big, fs::last_write_time(big) + std::chrono::seconds(2));
  const auto v2 = *file_version(big);
  const auto gz2 = cache.get(big, v2);
  ASSERT_NE(gz2, nullptr);
  EXPECT_EQ(test::gunzip(*gz2), text + "// more\n");
  EXPECT_EQ(cache.compressions(), 3u);
  // A version that is not the file's (it changed since) is not cached.
  EXPECT_EQ(cache.get(big, v), nullptr);

  // The bound holds: many files through a small cache.
  for (int k = 0; k < 40; ++k) {
    const fs::path f = dir / "www" / ("f" + std::to_string(k) + ".js");
    std::ofstream(f, std::ios::binary) << text << k;
    ASSERT_NE(cache.get(f, *file_version(f)), nullptr);
    EXPECT_LE(cache.bytes(), 64u * 1024u);
  }
  // Larger than the bound: compressed and served, but not kept.
  GzipCache small(256);
  EXPECT_NE(small.get(big, v2), nullptr);
  EXPECT_EQ(small.bytes(), 0u);
}

TEST(GzipCompress, RoundTrip) {
  const std::string data(100000, 'x');
  const std::string gz = gzip_compress(data);
  ASSERT_GE(gz.size(), 18u);
  EXPECT_EQ(static_cast<unsigned char>(gz[0]), 0x1f);  // the gzip magic
  EXPECT_EQ(static_cast<unsigned char>(gz[1]), 0x8b);
  EXPECT_EQ(test::gunzip(gz), data);
  EXPECT_EQ(test::gunzip(gzip_compress("")), "");
}

}  // namespace
}  // namespace pageturn::server
