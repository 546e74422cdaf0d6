/// Turn-cache tables computed on demand (server/on_demand.hpp): a hello for a
/// physical model on a page no table covers is served a live stand-in at once,
/// told the table's progress, then a ready from its own table, whose frames
/// follow; two preparers on one cache directory compute a key once and both
/// serve it; with no precompute workers the hello is refused as before.

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <variant>

#include <gtest/gtest.h>

#include "cache/store.hpp"
#include "protocol/frame.hpp"
#include "protocol/messages.hpp"
#include "server/on_demand.hpp"
#include "server/server.hpp"
#include "tests/server/client.hpp"
#include "tests/temp_dir.hpp"

namespace pageturn {
namespace {

namespace fs = std::filesystem;
using protocol::Ready;
using test::WsClient;

/// A page of the demo's height and other proportions (no table has its key).
/// A page and a paper no table covers: the paper is a custom one, given by its
/// numbers in another order than its canonical name's.
constexpr const char* kHello =
    R"({"type":"hello","model":"spring-dihedral","page":{"width":0.1547,"height":0.22},)"
    R"("grid":[20,30],"paper":"thickness=80,grammage=52,E=2.8"})";
constexpr const char* kCustomPaper = "grammage=52,thickness=80,E=2.8,nu=0.33";

/// A server on @p dir as its cache directory, with a web root inside it.
server::ServerConfig config(const test::TempDir& dir, int precompute_workers) {
  fs::create_directories(dir.path() / "www");
  std::ofstream(dir.path() / "www" / "index.html") << "<!doctype html>";
  server::ServerConfig c;
  c.port = 0;
  c.web_root = dir.path() / "www";
  c.cache_dir = dir.path();
  c.threads = 2;
  c.workers = 1;
  c.max_sessions = 16;
  c.precompute_workers = precompute_workers;
  return c;
}

protocol::ServerMessage next_text(WsClient& c, std::chrono::seconds timeout) {
  for (;;) {
    auto m = c.read(timeout);
    if (!m) throw std::runtime_error("no message within the time-out");
    if (!m->binary) return protocol::parse_server_message(m->data);
  }
}

TEST(OnDemand, AnUncoveredPageGetsALiveStandInAtOnceThenItsOwnTable) {
  test::TempDir cache("pageturn-on-demand");
  server::Server srv(config(cache, 1));
  srv.start();
  WsClient c;
  c.connect(srv.port());
  const auto t0 = std::chrono::steady_clock::now();
  c.send_text(kHello);
  auto first = next_text(c, std::chrono::seconds(10));
  ASSERT_TRUE(std::holds_alternative<Ready>(first));
  const Ready standin = std::get<Ready>(first);
  EXPECT_EQ(standin.model, "spring-dihedral");
  EXPECT_EQ(standin.paper, kCustomPaper);
  EXPECT_EQ(standin.source, protocol::Source::live);
  ASSERT_TRUE(standin.stand_in);
  EXPECT_EQ(*standin.stand_in, "peel3d");
  ASSERT_TRUE(standin.preparing);
  EXPECT_EQ(standin.preparing->second, 144);  // the default lattice, 24 x 6
  // Frames at once, from the stand-in, on the session's grid.
  c.send_text(test::grab(1, 0.1, 0.05, "bottom"));
  auto frame = c.read(std::chrono::seconds(10));
  ASSERT_TRUE(frame && frame->binary);
  auto decoded = protocol::decode_frame(frame->bytes());
  ASSERT_TRUE(std::holds_alternative<protocol::DecodedFrame>(decoded));
  EXPECT_EQ(std::get<protocol::DecodedFrame>(decoded).nx, 20);

  // Progress, then a ready from the table.
  int progress = 0;
  std::optional<Ready> exact;
  while (!exact) {
    auto m = next_text(c, std::chrono::seconds(240));
    if (auto* p = std::get_if<protocol::Progress>(&m)) {
      EXPECT_EQ(p->model, "spring-dihedral");
      EXPECT_EQ(p->total, 144);
      EXPECT_LE(p->done, p->total);
      ++progress;
    } else if (auto* r = std::get_if<Ready>(&m)) {
      exact = *r;
    } else {
      FAIL() << "unexpected message";
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("exact table after %.1f s (%d progress messages)\n", seconds, progress);
  EXPECT_EQ(exact->source, protocol::Source::cache);
  EXPECT_FALSE(exact->stand_in);
  EXPECT_EQ(exact->grid.nx, 20);
  EXPECT_DOUBLE_EQ(exact->page.width, 0.1547);
  EXPECT_EQ(exact->paper, kCustomPaper);
  // The table is in the directory, and the next frame comes from it.
  bool found = false;
  for (const auto& e : fs::directory_iterator(cache.path()))
    found |= e.path().extension() == ".ptcache" &&
             e.path().filename().string().find(std::string("spring-dihedral_0.1547x0.22_9x13_") +
                                               kCustomPaper) == 0;
  EXPECT_TRUE(found);
  c.send_text(test::grab(2, 0.1, 0.05, "bottom"));
  frame = c.read(std::chrono::seconds(10));
  ASSERT_TRUE(frame && frame->binary);
  // A second reader of the same page is served from the table at once.
  WsClient d;
  d.connect(srv.port());
  d.send_text(kHello);
  auto second = next_text(d, std::chrono::seconds(10));
  ASSERT_TRUE(std::holds_alternative<Ready>(second));
  EXPECT_EQ(std::get<Ready>(second).source, protocol::Source::cache);
  srv.stop();
}

TEST(OnDemand, TwoPreparersOnOneDirectoryComputeAKeyOnceAndBothServeIt) {
  // Two servers sharing a cache directory, as two processes would: each its
  // own store and preparer (the partial file's lock is per open file, so two
  // in one process exclude each other as two processes do).
  test::TempDir cache("pageturn-on-demand-two");
  auto store_a = std::make_shared<const server::CacheStore>(cache.path());
  auto store_b = std::make_shared<const server::CacheStore>(cache.path());
  server::TablePreparer a(cache.path(), store_a, 1), b(cache.path(), store_b, 1);
  std::mutex m;
  std::condition_variable cv;
  int ready = 0;
  auto listener = [&](const server::TablePreparer::Status& s) {
    if (s.state == server::TablePreparer::Status::State::ready) {
      const std::lock_guard lock(m);
      ++ready;
      cv.notify_all();
    }
    EXPECT_NE(s.state, server::TablePreparer::Status::State::failed) << s.message;
  };
  ModelOptions o;
  o.sheet = {0.13, 0.2};
  o.paper = "card250";
  a.request("spring-basic", o, nullptr, listener);
  b.request("spring-basic", o, nullptr, listener);
  {
    std::unique_lock lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(240), [&] { return ready == 2; }));
  }
  EXPECT_EQ(a.computed() + b.computed(), 1);
  EXPECT_EQ(a.adopted() + b.adopted(), 1);
  EXPECT_TRUE(store_a->find("spring-basic", server::on_demand_options(o)));
  EXPECT_TRUE(store_b->find("spring-basic", server::on_demand_options(o)));
}

TEST(OnDemand, AtMostAFewDozenTablesWaitAndTheRestAreRefused) {
  // A script asking for one page size after another: the queue is bounded,
  // and what is beyond it is refused, not queued.
  test::TempDir cache("pageturn-on-demand-full");
  auto store = std::make_shared<const server::CacheStore>(cache.path());
  server::TablePreparer p(cache.path(), store, 1);
  int refused = 0, queued = 0;
  for (int k = 0; k < 60; ++k) {
    ModelOptions o;
    o.sheet = {0.1 + 0.001 * k, 0.2};
    o.paper = "card250";
    try {
      p.request("fem-shell", o, nullptr, [](const server::TablePreparer::Status&) {});
      ++queued;
    } catch (const server::PreparerFull& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("try again later"), std::string::npos);
    }
  }
  // One may have started running (it is then no longer waiting).
  EXPECT_GE(queued, static_cast<int>(server::TablePreparer::kMaxQueued));
  EXPECT_LE(queued, static_cast<int>(server::TablePreparer::kMaxQueued) + 1);
  EXPECT_EQ(queued + refused, 60);
}  // the preparer stops its running precompute on destruction

TEST(OnDemand, WithoutPrecomputeWorkersTheHelloIsRefusedAsBefore) {
  test::TempDir cache("pageturn-on-demand-off");
  server::Server srv(config(cache, 0));
  srv.start();
  WsClient c;
  c.connect(srv.port());
  c.send_text(kHello);
  auto m = next_text(c, std::chrono::seconds(10));
  ASSERT_TRUE(std::holds_alternative<protocol::ErrorReply>(m));
  EXPECT_EQ(std::get<protocol::ErrorReply>(m).code, "not_cached");
  srv.stop();
}

}  // namespace
}  // namespace pageturn
