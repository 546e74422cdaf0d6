/// The turn cache served end to end: the server in-process with a cache
/// directory, a real WebSocket client: hello → ready with source "cache" → grab →
/// a frame equal to the interpolated pose; not_cached with the precompute command
/// for a key without a file; a corrupt file at start-up refused while the rest is
/// served.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "cache/precompute.hpp"
#include "cache/store.hpp"
#include "models/registry.hpp"
#include "protocol/frame.hpp"
#include "protocol/messages.hpp"
#include "server/server.hpp"
#include "tests/server/client.hpp"

namespace pageturn {
namespace {

namespace fs = std::filesystem;
using protocol::DecodedFrame;
using protocol::ErrorReply;
using protocol::Ready;
using test::WsClient;

/// The physical model served from the cache in these tests (any cache-served
/// model will do: the machinery does not care which), small to be quick; a point
/// the solver cannot reach holds its neighbour's pose (--keep-going).
constexpr const char* kModel = "fem-shell";
constexpr Grid kGrid{4, 6};
constexpr cache::Lattice kLattice{4, 3};

std::optional<test::Message> read_one(WsClient& c) { return c.read(std::chrono::seconds(20)); }

Ready expect_ready(WsClient& c) {
  auto m = read_one(c);
  if (!m || m->binary) throw std::runtime_error("expected ready");
  auto parsed = protocol::parse_server_message(m->data);
  if (!std::holds_alternative<Ready>(parsed))
    throw std::runtime_error("expected ready, got " + m->data);
  return std::get<Ready>(parsed);
}

ErrorReply expect_error(WsClient& c) {
  auto m = read_one(c);
  if (!m || m->binary) throw std::runtime_error("expected an error");
  auto parsed = protocol::parse_server_message(m->data);
  if (!std::holds_alternative<ErrorReply>(parsed))
    throw std::runtime_error("expected an error, got " + m->data);
  return std::get<ErrorReply>(parsed);
}

DecodedFrame expect_frame(WsClient& c) {
  auto m = read_one(c);
  if (!m || !m->binary) throw std::runtime_error("expected a frame");
  auto decoded = protocol::decode_frame(m->bytes());
  if (!std::holds_alternative<DecodedFrame>(decoded)) throw std::runtime_error("undecodable frame");
  return std::get<DecodedFrame>(decoded);
}

using test::grab;

ModelOptions options() {
  ModelOptions o;
  o.grid = kGrid;
  return o;
}

class ServeCache : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("pageturn-serve-cache-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_ / "www");
    std::ofstream(*dir_ / "www" / "index.html") << "<!doctype html>";
    const auto key = precompute_key(kModel, options(), kLattice);
    const auto bytes = compute_cache_file(key, 2, true);
    std::ofstream(*dir_ / cache::file_name(key), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    // A corrupt file for another grid: refused at start-up, never served.
    ModelOptions other = options();
    other.grid = {3, 3};
    const auto bad_key = precompute_key(kModel, other, kLattice);
    auto bad = compute_cache_file(bad_key, 2, true);
    bad[bad.size() / 2] ^= 0x01;
    std::ofstream(*dir_ / cache::file_name(bad_key), std::ios::binary)
        .write(reinterpret_cast<const char*>(bad.data()), static_cast<std::streamsize>(bad.size()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  void SetUp() override {
    server::ServerConfig config;
    config.port = 0;
    config.web_root = *dir_ / "www";
    config.cache_dir = *dir_;
    config.threads = 2;
    config.workers = 1;
    config.max_sessions = 64;
    server_ = std::make_unique<server::Server>(config);
    server_->start();
  }
  void TearDown() override { server_->stop(); }
  unsigned short port() const { return server_->port(); }

  static inline fs::path* dir_ = nullptr;
  std::unique_ptr<server::Server> server_;
};

TEST_F(ServeCache, HelloReadyFromCacheAndFramesEqualTheInterpolatedPose) {
  WsClient c;
  c.connect(port());
  c.send_text(std::string(R"({"type":"hello","model":")") + kModel +
              R"(","grid":[4,6],"encoding":"f32"})");
  const Ready r = expect_ready(c);
  EXPECT_EQ(r.model, kModel);
  EXPECT_EQ(r.source, protocol::Source::cache);
  EXPECT_NE(std::find(r.models.begin(), r.models.end(), kModel), r.models.end());

  // The reference: the same table read through the store directly.
  const server::CacheStore store(*dir_);
  auto reference = store.make_model(kModel, options());
  ASSERT_TRUE(reference);
  Pose want;
  std::uint32_t seq = 10;
  for (auto [x, y, corner] : {std::tuple{0.11, 0.02, "bottom"}, std::tuple{0.0, 0.07, "bottom"},
                              std::tuple{-0.09, 0.01, "bottom"}, std::tuple{0.05, 0.2, "top"}}) {
    c.send_text(grab(++seq, x, y, corner));
    const DecodedFrame f = expect_frame(c);
    EXPECT_EQ(f.seq, seq);
    EXPECT_EQ(f.corner() == Corner::top, std::string_view(corner) == "top");
    reference->pose({x, y, std::string_view(corner) == "top" ? Corner::top : Corner::bottom}, want);
    const auto got = f.grid_vertices(0.22);
    ASSERT_EQ(got.size(), want.vertices.size());
    double worst = 0;
    for (std::size_t k = 0; k < got.size(); ++k)
      worst = std::max(worst, norm(got[k] - want.vertices[k]));
    EXPECT_LT(worst, 1e-6) << "grab " << seq;  // f32 rounding of the frame
    EXPECT_NEAR(f.progress, want.progress, 1e-6);
  }
}

TEST_F(ServeCache, ASimilarPageIsServedFromTheTableScaledAndReadySaysSo) {
  // Twice the page on a paper of the same density and stiffness twice as
  // thick: the same dimensionless page (cache/store.hpp, similar_scale).
  WsClient c;
  c.connect(port());
  c.send_text(std::string(R"({"type":"hello","model":")") + kModel +
              R"(","grid":[4,6],"encoding":"f32","page":{"width":0.3,"height":0.44},)"
              R"("paper":"grammage=80,thickness=200,E=3.5"})");
  const Ready r = expect_ready(c);
  EXPECT_EQ(r.source, protocol::Source::cache);
  EXPECT_EQ(r.paper, "grammage=80,thickness=200,E=3.5,nu=0.33");
  ASSERT_TRUE(r.scaled_from);
  EXPECT_DOUBLE_EQ(r.scaled_from->page.width, 0.15);
  EXPECT_DOUBLE_EQ(r.scaled_from->page.height, 0.22);
  EXPECT_EQ(r.scaled_from->paper, "office80");
  EXPECT_DOUBLE_EQ(r.scaled_from->scale, 2);
  const server::CacheStore store(*dir_);
  auto reference = store.make_model(kModel, options());
  Pose want;
  c.send_text(grab(3, 0.16, 0.3, "top"));
  const DecodedFrame f = expect_frame(c);
  reference->pose({0.08, 0.15, Corner::top}, want);
  const auto got = f.grid_vertices(0.44);
  ASSERT_EQ(got.size(), want.vertices.size());
  for (std::size_t k = 0; k < got.size(); ++k)
    EXPECT_LT(norm(got[k] - 2.0 * want.vertices[k]), 2e-6) << k;
  // The table's own page is told nothing of the kind.
  WsClient d;
  d.connect(port());
  d.send_text(std::string(R"({"type":"hello","model":")") + kModel + R"(","grid":[4,6]})");
  EXPECT_FALSE(expect_ready(d).scaled_from);
}

TEST_F(ServeCache, MissingKeyIsNotCachedWithTheCommandThatFillsIt) {
  WsClient c;
  c.connect(port());
  c.send_text(std::string(R"({"type":"hello","model":")") + kModel +
              R"(","grid":[4,6],"paper":"survey"})");
  const ErrorReply e = expect_error(c);
  EXPECT_EQ(e.code, "not_cached");
  EXPECT_NE(e.message.find("pageturn precompute --model " + std::string(kModel) +
                           " --page 0.15x0.22 --grid 4x6 --paper survey"),
            std::string::npos)
      << e.message;
  EXPECT_NE(e.message.find("--cache-dir DIR"), std::string::npos) << e.message;
  EXPECT_EQ(e.message.find(dir_->string()), std::string::npos)
      << "the server's own directory is not a client's business: " << e.message;
  // The connection stays usable: a live model still works.
  c.send_text(R"({"type":"hello","model":"cone"})");
  EXPECT_EQ(expect_ready(c).source, protocol::Source::live);
}

TEST_F(ServeCache, CorruptFileAtStartUpIsRefusedAndTheRestServed) {
  const auto store = server::CacheStore::shared(*dir_);
  ASSERT_EQ(store->refused().size(), 1u);
  EXPECT_NE(store->refused()[0].path.filename().string().find("_3x3_"), std::string::npos);
  EXPECT_NE(store->refused()[0].reason.find("checksum"), std::string::npos);
  // The refused file is never served: its grid is answered from the valid
  // table (4x6, resampled to 3x3), and another paper, with no file, is not_cached.
  WsClient c;
  c.connect(port());
  c.send_text(std::string(R"({"type":"hello","model":")") + kModel + R"(","grid":[3,3]})");
  const auto resampled = expect_ready(c);
  EXPECT_EQ(resampled.source, protocol::Source::cache);
  EXPECT_EQ(resampled.grid.nx, 3);
  c.send_text(std::string(R"({"type":"hello","model":")") + kModel +
              R"(","grid":[3,3],"paper":"survey"})");
  EXPECT_EQ(expect_error(c).code, "not_cached");
  c.send_text(std::string(R"({"type":"hello","model":")") + kModel + R"(","grid":[4,6]})");
  EXPECT_EQ(expect_ready(c).source, protocol::Source::cache);
}

}  // namespace
}  // namespace pageturn
