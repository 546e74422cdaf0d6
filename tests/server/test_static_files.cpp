/// The web root's rules without a server: what resolves, what is refused, and
/// the content types.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "models/core/error.hpp"
#include "server/static_files.hpp"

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

}  // namespace
}  // namespace pageturn::server
