/// Integration tests of the server over loopback with a real Beast WebSocket
/// client: the server library in-process on an ephemeral port, and the real
/// `pageturn serve` binary as a child process (shutdown, memory of a reader that
/// never reads). Geometry is checked against `pageturn solve` run as a program.

#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <variant>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "protocol/frame.hpp"
#include "protocol/messages.hpp"
#include "server/metrics.hpp"
#include "server/server.hpp"
#include "tests/server/client.hpp"

namespace pageturn {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using protocol::DecodedFrame;
using protocol::ErrorReply;
using protocol::Ready;
using test::Message;
using test::WsClient;

// ---------------------------------------------------------------- helpers

Ready expect_ready(WsClient& c) {
  auto m = c.read();
  if (!m) throw std::runtime_error("no ready: connection closed or timed out");
  if (m->binary) throw std::runtime_error("expected ready, got a binary frame");
  auto parsed = protocol::parse_server_message(m->data);
  if (!std::holds_alternative<Ready>(parsed))
    throw std::runtime_error("expected ready, got " + m->data);
  return std::get<Ready>(parsed);
}

ErrorReply expect_error(WsClient& c) {
  auto m = c.read();
  if (!m) throw std::runtime_error("no error reply: connection closed or timed out");
  if (m->binary) throw std::runtime_error("expected an error, got a binary frame");
  auto parsed = protocol::parse_server_message(m->data);
  if (!std::holds_alternative<ErrorReply>(parsed))
    throw std::runtime_error("expected an error, got " + m->data);
  return std::get<ErrorReply>(parsed);
}

DecodedFrame expect_frame(WsClient& c) {
  auto m = c.read();
  if (!m) throw std::runtime_error("no frame: connection closed or timed out");
  if (!m->binary) throw std::runtime_error("expected a frame, got " + m->data);
  auto decoded = protocol::decode_frame(m->bytes());
  if (!std::holds_alternative<DecodedFrame>(decoded))
    throw std::runtime_error("undecodable frame: " +
                             std::get<protocol::ProtocolError>(decoded).message);
  return std::get<DecodedFrame>(decoded);
}

using test::grab;

/// `pageturn solve` for the same input, as JSON.
json solve(const std::string& model, int nx, int ny, double x, double y,
           const std::string& corner) {
  char pointer[64];
  std::snprintf(pointer, sizeof pointer, "%.17g,%.17g", x, y);
  const std::string cmd = test::binary_dir() + "/pageturn solve --model " + model + " --grid " +
                          std::to_string(nx) + "x" + std::to_string(ny) + " --pointer " + pointer +
                          " --corner " + corner + " --format json";
  return json::parse(test::run_command(cmd));
}

Vec3 vec(const json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

/// A scratch web root: a few files of each content type, a secret outside it,
/// and symlinks leading out.
struct WebFixture {
  fs::path dir;
  fs::path root;
  WebFixture() {
    dir = fs::temp_directory_path() / ("pageturn-serve-test-" + std::to_string(getpid()));
    fs::remove_all(dir);
    root = dir / "www";
    fs::create_directories(root / "sub");
    write(dir / "secret.txt", "TOPSECRET");
    write(root / "index.html", "<!doctype html><title>book</title>");
    write(root / "app.mjs", "export const a = 1;");
    write(root / "old.js", "var a = 1;");
    write(root / "data.json", "{}");
    write(root / "icon.svg", "<svg/>");
    write(root / "m.wasm", std::string("\0asm", 4));
    write(root / "s.css", "body{}");
    write(root / "p.png", "PNG");
    write(root / "p.jpg", "JPG");
    write(root / "sub" / "index.html", "sub index");
    fs::create_symlink(dir / "secret.txt", root / "escape.txt");
    fs::create_symlink(dir, root / "outside");
    fs::create_symlink(root / "app.mjs", root / "inner.mjs");
  }
  ~WebFixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  static void write(const fs::path& p, const std::string& s) {
    std::ofstream(p, std::ios::binary) << s;
  }
};

class InProcess : public ::testing::Test {
 protected:
  void SetUp() override { start({}); }
  void TearDown() override {
    if (server) server->stop();
  }
  void start(server::ServerConfig config) {
    if (server) server->stop();
    server.reset();
    config.port = 0;
    config.web_root = web.root;
    config.threads = 2;
    config.workers = 2;
    if (config.max_sessions == server::ServerConfig{}.max_sessions) config.max_sessions = 16;
    config.max_grid = 64;
    server = std::make_unique<server::Server>(config);
    server->start();
    port = server->port();
  }
  std::unique_ptr<WsClient> connect_hello(const std::string& hello = R"({"type":"hello"})") {
    auto c = std::make_unique<WsClient>();
    c->connect(port);
    c->send_text(hello);
    (void)expect_ready(*c);
    return c;
  }

  WebFixture web;
  std::unique_ptr<server::Server> server;
  unsigned short port = 0;
};

// ---------------------------------------------------------------- hello / ready

TEST_F(InProcess, HelloGetsReadyWithDefaultsAndLimits) {
  WsClient c;
  c.connect(port);
  c.send_text(R"({"type":"hello"})");
  const Ready r = expect_ready(c);
  EXPECT_EQ(r.protocol, 1);
  EXPECT_EQ(r.model, "cone");
  EXPECT_EQ(r.grid.nx, 16);
  EXPECT_EQ(r.grid.ny, 24);
  EXPECT_FALSE(r.requested_grid.has_value());
  EXPECT_EQ(r.paper, "office80");
  EXPECT_EQ(r.encoding, protocol::Encoding::q16);
  EXPECT_EQ(r.source, protocol::Source::live);
  const std::set<std::string> models(r.models.begin(), r.models.end());
  EXPECT_EQ(models, (std::set<std::string>{"peel2d", "peel3d", "cylinder", "cone"}));
  EXPECT_EQ(r.limits.max_grid.nx, 64);
  EXPECT_EQ(r.limits.max_grid.ny, 64);
  EXPECT_EQ(r.limits.max_message_bytes, protocol::kMaxControlMessageBytes);
  EXPECT_EQ(r.limits.max_sessions, 16u);
}

TEST_F(InProcess, GridIsCappedAndSaidSoInReady) {
  WsClient c;
  c.connect(port);
  c.send_text(R"({"type":"hello","model":"peel3d","grid":[100,200],"encoding":"f32"})");
  const Ready r = expect_ready(c);
  EXPECT_EQ(r.grid.nx, 64);
  EXPECT_EQ(r.grid.ny, 64);
  ASSERT_TRUE(r.requested_grid.has_value());
  EXPECT_EQ(r.requested_grid->nx, 100);
  EXPECT_EQ(r.requested_grid->ny, 200);
  // 64 x 64 is above the inline limit: this pose runs on the worker pool.
  c.send_text(grab(3, 0.08, 0.05));
  const DecodedFrame f = expect_frame(c);
  EXPECT_EQ(f.seq, 3u);
  EXPECT_EQ(f.nx, 64);
  EXPECT_EQ(f.ny, 64);
  EXPECT_EQ(f.point_count, 64u * 64u);
}

// ---------------------------------------------------------------- grab == solve

using GrabCase = std::tuple<std::string, std::string, std::string>;  // model, encoding, corner
class GrabMatchesSolve : public InProcess, public ::testing::WithParamInterface<GrabCase> {};

TEST_P(GrabMatchesSolve, DecodedFrameEqualsSolveOutput) {
  const auto& [model, encoding, corner] = GetParam();
  WsClient c;
  c.connect(port);
  c.send_text(R"({"type":"hello","model":")" + model + R"(","grid":[12,20],"encoding":")" +
              encoding + R"("})");
  const Ready r = expect_ready(c);
  ASSERT_EQ(r.model, model);
  const double x = 0.09, y = corner == "top" ? 0.19 : 0.03;
  c.send_text(grab(41, x, y, corner.c_str()));
  const DecodedFrame f = expect_frame(c);
  const json want = solve(model, 12, 20, x, y, corner);
  EXPECT_EQ(f.seq, 41u);
  EXPECT_EQ(f.corner() == Corner::top, corner == "top");
  const bool q16 = encoding == "q16";
  EXPECT_EQ(f.encoding, q16 ? protocol::Encoding::q16 : protocol::Encoding::f32);

  // Tolerance per axis: f32 rounding, or the q16 bound of the frame's box.
  std::array<double, 3> tol{};
  for (int a = 0; a < 3; ++a)
    tol[a] = q16 ? protocol::q16_error_bound(f.offset[a], f.offset[a] + 65535.0 * f.scale[a]) + 1e-9
                 : 1e-7;
  auto close_to = [&](Vec3 got, Vec3 exp) {
    return std::abs(got.x - exp.x) <= tol[0] && std::abs(got.y - exp.y) <= tol[1] &&
           std::abs(got.z - exp.z) <= tol[2];
  };

  std::size_t checked = 0;
  if (model == "peel2d") {
    ASSERT_EQ(f.kind, protocol::FrameKind::polygons);
    const auto& polys = want.at("polygons");
    ASSERT_EQ(f.polygons.size(), polys.size());
    for (std::size_t p = 0; p < polys.size(); ++p) {
      const auto& pts = polys[p].at("points");
      ASSERT_EQ(f.polygons[p].points.size(), pts.size());
      const std::string side = polys[p].at("side");
      EXPECT_EQ(f.polygons[p].side, side == "front"  ? Side::front
                                    : side == "back" ? Side::back
                                                     : Side::beneath);
      for (std::size_t k = 0; k < pts.size(); ++k, ++checked)
        EXPECT_TRUE(close_to(f.polygons[p].points[k], vec(pts[k])))
            << "polygon " << p << " point " << k;
    }
  } else {
    const auto got = f.grid_vertices(0.22);
    const auto& verts = want.at("vertices");
    ASSERT_EQ(got.size(), verts.size());
    ASSERT_EQ(got.size(), 12u * 20u);
    if (model == "cylinder") {
      EXPECT_EQ(f.kind, protocol::FrameKind::profile);
    }
    for (std::size_t k = 0; k < verts.size(); ++k, ++checked)
      EXPECT_TRUE(close_to(got[k], vec(verts[k]))) << "vertex " << k;
  }
  EXPECT_GT(checked, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    LiveModels, GrabMatchesSolve,
    ::testing::Combine(::testing::Values("peel2d", "peel3d", "cylinder", "cone"),
                       ::testing::Values("f32", "q16"), ::testing::Values("bottom", "top")),
    [](const auto& info) {
      return std::get<0>(info.param) + "_" + std::get<1>(info.param) + "_" +
             std::get<2>(info.param);
    });

// ---------------------------------------------------------------- model switch

TEST_F(InProcess, ModelSwitchAnswersReadyAndChangesTheGeometry) {
  auto c = connect_hello(R"({"type":"hello","model":"cone","encoding":"f32"})");
  c->send_text(grab(1, 0.1, 0.04));
  EXPECT_EQ(expect_frame(*c).kind, protocol::FrameKind::grid);

  c->send_text(R"({"type":"model","model":"cylinder"})");
  const Ready r = expect_ready(*c);
  EXPECT_EQ(r.model, "cylinder");
  EXPECT_EQ(r.encoding, protocol::Encoding::f32);  // kept from hello
  c->send_text(grab(2, 0.1, 0.04));
  const DecodedFrame f = expect_frame(*c);
  EXPECT_EQ(f.kind, protocol::FrameKind::profile);
  const json want = solve("cylinder", 16, 24, 0.1, 0.04, "bottom");
  const auto got = f.grid_vertices(0.22);
  ASSERT_EQ(got.size(), want.at("vertices").size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    const Vec3 w = vec(want["vertices"][k]);
    EXPECT_NEAR(got[k].x, w.x, 1e-7);
    EXPECT_NEAR(got[k].z, w.z, 1e-7);
  }

  // A refused switch keeps the model in force.
  c->send_text(R"({"type":"model","model":"origami"})");
  EXPECT_EQ(expect_error(*c).code, "unknown_model");
  c->send_text(grab(3, 0.05, 0.04));
  EXPECT_EQ(expect_frame(*c).kind, protocol::FrameKind::profile);

  c->send_text(R"({"type":"model","model":"peel2d","grid":[8,8]})");
  const Ready r2 = expect_ready(*c);
  EXPECT_EQ(r2.model, "peel2d");
  EXPECT_EQ(r2.grid.nx, 8);
  c->send_text(grab(4, 0.05, 0.04));
  EXPECT_EQ(expect_frame(*c).kind, protocol::FrameKind::polygons);
}

TEST_F(InProcess, UnchangedPoseSendsNoFrame) {
  auto c = connect_hello();
  c->send_text(grab(1, 0.1, 0.04));
  EXPECT_EQ(expect_frame(*c).seq, 1u);
  c->send_text(grab(2, 0.1, 0.04));  // same pointer: same pose, no frame
  c->send_text("not json");          // answered after grab 2 was handled
  EXPECT_EQ(expect_error(*c).code, "bad_json");
  c->send_text(grab(3, 0.11, 0.04));
  EXPECT_EQ(expect_frame(*c).seq, 3u);
  const std::string metrics = server->metrics().prometheus();
  EXPECT_NE(metrics.find("pageturn_frames_unchanged_total 1\n"), std::string::npos) << metrics;
}

// ---------------------------------------------------------------- bad input

struct BadInput {
  std::string name;
  std::string text;  ///< empty with binary = true: a binary message
  std::string code;
  bool binary = false;
};

std::vector<BadInput> bad_inputs() {
  return {
      {"not_json", "grab me", "bad_json"},
      {"empty", "", "bad_json"},
      {"truncated", R"({"type":"grab","seq":1)", "bad_json"},
      {"nan", R"({"type":"grab","seq":6,"x":NaN,"y":0})", "bad_json"},
      {"infinity", R"({"type":"grab","seq":6,"x":Infinity,"y":0})", "bad_json"},
      {"huge_number", R"({"type":"grab","seq":6,"x":1e999,"y":0})", "bad_json"},
      {"array", "[1,2,3]", "bad_message"},
      {"no_type", R"({"seq":1})", "bad_message"},
      {"type_not_string", R"({"type":7})", "bad_message"},
      {"unknown_type", R"({"type":"fly"})", "bad_message"},
      {"x_string", R"({"type":"grab","seq":5,"x":"0.1","y":0})", "bad_message"},
      {"missing_y", R"({"type":"grab","seq":5,"x":0.1})", "bad_message"},
      {"missing_seq", R"({"type":"grab","x":0.1,"y":0})", "bad_message"},
      {"x_too_large", R"({"type":"grab","seq":7,"x":1e300,"y":0})", "out_of_range"},
      {"negative_seq", R"({"type":"grab","seq":-1,"x":0.1,"y":0})", "out_of_range"},
      {"seq_too_large", R"({"type":"grab","seq":4294967296,"x":0.1,"y":0})", "out_of_range"},
      {"bad_corner", R"({"type":"grab","seq":8,"x":0.1,"y":0,"corner":"left"})", "out_of_range"},
      {"protocol_2", R"({"type":"hello","protocol":2})", "unsupported_protocol"},
      {"unknown_model", R"({"type":"hello","model":"banana"})", "unknown_model"},
      {"unknown_paper", R"({"type":"hello","paper":"papyrus"})", "unknown_paper"},
      {"grid_too_small", R"({"type":"hello","grid":[1,24]})", "out_of_range"},
      {"grid_not_array", R"({"type":"hello","grid":"16x24"})", "bad_message"},
      {"negative_page", R"({"type":"hello","page":{"width":-1,"height":0.2}})", "out_of_range"},
      {"bad_encoding", R"({"type":"hello","encoding":"png"})", "out_of_range"},
      {"cache_model", R"({"type":"hello","model":"fem-shell"})", "not_cached"},
      {"model_without_name", R"({"type":"model"})", "bad_message"},
      {"oversized", "{\"type\":\"grab\",\"pad\":\"" + std::string(5000, 'a') + "\"}", "too_large"},
      {"binary", "\x01\x02\x03", "binary_not_expected", true},
  };
}

TEST_F(InProcess, EveryBadInputIsAnsweredAndNothingBreaks) {
  auto a = connect_hello();
  auto b = connect_hello(R"({"type":"hello","model":"peel3d"})");
  std::uint32_t seq = 100;
  double x = 0.02;
  for (const auto& bad : bad_inputs()) {
    SCOPED_TRACE(bad.name);
    if (bad.binary)
      a->send_binary({reinterpret_cast<const std::uint8_t*>(bad.text.data()), bad.text.size()});
    else
      a->send_text(bad.text);
    const ErrorReply e = expect_error(*a);
    EXPECT_EQ(e.code, bad.code) << e.message;
    EXPECT_FALSE(e.message.empty());
    if (bad.name == "x_string" || bad.name == "x_too_large" || bad.name == "bad_corner") {
      ASSERT_TRUE(e.seq.has_value());
    }
    // The same connection still works, with its settings (cone) in force...
    x += 0.004;
    a->send_text(grab(++seq, x, 0.03));
    const DecodedFrame fa = expect_frame(*a);
    EXPECT_EQ(fa.seq, seq);
    EXPECT_EQ(fa.kind, protocol::FrameKind::grid);
    // ...and so does another session.
    b->send_text(grab(seq, x, 0.05));
    EXPECT_EQ(expect_frame(*b).seq, seq);
  }
  for (const auto& bad : bad_inputs())
    EXPECT_GE(server->metrics().errors(bad.code), 1u) << bad.code;
}

TEST_F(InProcess, GrabReleaseAndModelBeforeHelloAreNotReady) {
  WsClient c;
  c.connect(port);
  c.send_text(grab(9, 0.1, 0.02));
  const ErrorReply e = expect_error(c);
  EXPECT_EQ(e.code, "not_ready");
  ASSERT_TRUE(e.seq.has_value());
  EXPECT_EQ(*e.seq, 9u);
  c.send_text(R"({"type":"release","seq":10})");
  EXPECT_EQ(expect_error(c).code, "not_ready");
  c.send_text(R"({"type":"model","model":"cone"})");
  EXPECT_EQ(expect_error(c).code, "not_ready");
  // A refused hello (cache model without cache) leaves the session not ready.
  c.send_text(R"({"type":"hello","model":"spring-basic"})");
  EXPECT_EQ(expect_error(c).code, "not_cached");
  c.send_text(grab(11, 0.1, 0.02));
  EXPECT_EQ(expect_error(c).code, "not_ready");
  c.send_text(R"({"type":"hello","model":"cone"})");
  EXPECT_EQ(expect_ready(c).model, "cone");
  c.send_text(R"({"type":"release"})");  // accepted silently
  c.send_text(grab(12, 0.1, 0.02));
  EXPECT_EQ(expect_frame(c).seq, 12u);
}

TEST_F(InProcess, RepeatedBinaryMessagesCloseWithPolicyError) {
  auto other = connect_hello();
  auto c = connect_hello();
  const std::uint8_t bytes[] = {1, 2, 3};
  for (int k = 0; k < 3; ++k) c->send_binary(bytes);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(expect_error(*c).code, "binary_not_expected");
  EXPECT_FALSE(c->read().has_value());
  EXPECT_EQ(c->close_code(), 1008);  // policy_error
  other->send_text(grab(1, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*other).seq, 1u);
}

TEST_F(InProcess, RepeatedOversizedMessagesCloseWithPolicyError) {
  auto c = connect_hello();
  const std::string big(protocol::kMaxControlMessageBytes + 1, ' ');
  for (int k = 0; k < 3; ++k) c->send_text(big);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(expect_error(*c).code, "too_large");
  EXPECT_FALSE(c->read().has_value());
  EXPECT_EQ(c->close_code(), 1008);
}

/// websocket_session::kReadMessageMax (not visible here without Beast).
std::size_t websocket_limit() { return 4 * protocol::kMaxControlMessageBytes; }

TEST_F(InProcess, MessageBeyondTheReadLimitIsClosedTooBig) {
  auto other = connect_hello();
  auto c = connect_hello();
  // Just over the hard limit, so that the whole message is usually written before
  // the server closes; when the server is quicker the write fails (broken pipe).
  bool written = true;
  try {
    c->send_text(std::string(websocket_limit() + 1024, 'x'));
  } catch (const std::exception&) {
    written = false;
  }
  EXPECT_FALSE(c->read().has_value());
  if (written) {
    EXPECT_EQ(c->close_code(), 1009);  // too_big, by Beast's read_message_max
  }
  other->send_text(grab(1, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*other).seq, 1u);
}

// ---------------------------------------------------------------- session cap

TEST_F(InProcess, SessionCapAnswersOverloadedAndCloses) {
  server::ServerConfig config;
  config.max_sessions = 2;
  start(config);
  auto a = connect_hello();
  auto b = connect_hello();
  WsClient c;
  c.connect(port);
  EXPECT_EQ(expect_error(c).code, "overloaded");
  EXPECT_FALSE(c.read().has_value());
  EXPECT_EQ(c.close_code(), 1013);  // try_again_later
  // The admitted sessions are unaffected.
  a->send_text(grab(1, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*a).seq, 1u);
  // A freed place is given to the next reader.
  b->close();
  b.reset();
  bool admitted = false;
  for (int attempt = 0; attempt < 200 && !admitted; ++attempt) {
    WsClient d;
    d.connect(port);
    d.send_text(R"({"type":"hello"})");
    auto m = d.read();
    admitted =
        m && !m->binary && std::holds_alternative<Ready>(protocol::parse_server_message(m->data));
    if (!admitted) usleep(10000);
  }
  EXPECT_TRUE(admitted);
}

TEST_F(InProcess, OnlyMessagesKeepASessionAliveNotPongs) {
  server::ServerConfig config;
  config.idle_timeout_seconds = 0.6;  // a check every 0.3 s
  start(config);
  auto talking = connect_hello();
  auto pongs_only = connect_hello();
  // `talking` sends a message every 0.2 s: open after four idle timeouts.
  for (int k = 0; k < 12; ++k) {
    talking->send_text(R"({"type":"release"})");
    usleep(200000);
  }
  talking->send_text(grab(1, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*talking).seq, 1u) << "the server closed a peer that kept talking";
  // `pongs_only` was reading all the time (Beast answers the server's pings
  // inside the read) but said nothing: it is idle, and was closed.
  EXPECT_FALSE(pongs_only->read(std::chrono::milliseconds(3000)).has_value());
  EXPECT_FALSE(pongs_only->timed_out()) << "a peer that only answered pings is still open";
  auto fresh = connect_hello();
  fresh->send_text(grab(2, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*fresh).seq, 2u);
}

TEST_F(InProcess, ASessionWithoutAHelloInTimeIsClosed) {
  server::ServerConfig config;
  config.hello_timeout_seconds = 0.5;
  start(config);
  WsClient quiet;
  quiet.connect(port);
  auto greeted = connect_hello();
  const ErrorReply e = expect_error(quiet);
  EXPECT_EQ(e.code, "not_ready");
  EXPECT_NE(e.message.find("no hello"), std::string::npos) << e.message;
  EXPECT_FALSE(quiet.read().has_value());
  EXPECT_EQ(quiet.close_code(), 1008);
  // A session that said hello in time is not affected, however long it lasts.
  usleep(700000);
  greeted->send_text(grab(1, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*greeted).seq, 1u);
}

TEST_F(InProcess, SixtyFourRefusalsInARowCloseTheSessionEvenBeforeHello) {
  // Grabs before a hello are refused (not_ready): 64 in a row close the
  // session (PROTOCOL.md §8), as malformed messages do.
  WsClient c;
  c.connect(port);
  int refused = 0;
  for (int k = 0; k < 70; ++k) c.send_text(grab(static_cast<std::uint32_t>(k), 0.1, 0.02));
  for (;;) {
    auto m = c.read(std::chrono::seconds(5));
    if (!m) break;
    ASSERT_FALSE(m->binary);
    ++refused;
  }
  EXPECT_EQ(refused, 65);  // the 65th refusal is the one over the limit
  EXPECT_EQ(c.close_code(), 1008);
  // A refusal between answered messages does not add up.
  auto d = connect_hello();
  for (int k = 0; k < 100; ++k) {
    d->send_text(R"({"type":"hello","model":"no-such-model"})");
    EXPECT_EQ(expect_error(*d).code, "unknown_model");
    d->send_text(grab(static_cast<std::uint32_t>(k), 0.02 + 0.001 * k, 0.02));
    EXPECT_EQ(expect_frame(*d).seq, static_cast<std::uint32_t>(k));
  }
}

TEST_F(InProcess, APeerThatNeverReadsIsClosedAtTheWriteDeadline) {
  server::ServerConfig config;
  config.write_timeout_seconds = 1;
  start(config);
  auto other = connect_hello();
  WsClient lazy;
  lazy.connect(port, "/ws", 4096);
  // Big frames (64 x 64 f32: 49 KB each) fill the socket buffers after a few.
  lazy.send_text(R"({"type":"hello","model":"cone","grid":[64,64],"encoding":"f32"})");
  // Grabs for 3 s, each a new pose (so a frame each), never reading: the
  // socket buffers fill and a write waits past the deadline.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  for (std::uint32_t k = 0; std::chrono::steady_clock::now() < until; ++k) {
    try {
      lazy.send_text(grab(k, 0.02 + 0.12 * (k % 97) / 97.0, 0.01 + 0.1 * (k % 13) / 13.0));
    } catch (const std::exception&) {
      break;  // the server closed it: the send fails
    }
    usleep(1000);
  }
  EXPECT_GE(server->metrics().errors("write_timeout"), 1u);
  // What the kernel holds is read, then the end: the server closed it.
  int messages = 0;
  while (lazy.read(std::chrono::seconds(5))) ++messages;
  EXPECT_FALSE(lazy.timed_out()) << "still open after " << messages << " messages";
  // The others are served as ever.
  other->send_text(grab(1, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*other).seq, 1u);
}

TEST_F(InProcess, HellosFasterThanAnyReaderMakesThemAreTooFast) {
  auto c = connect_hello();  // one token used
  int ready = 0, too_fast = 0;
  for (int k = 0; k < 40; ++k) c->send_text(R"({"type":"model","model":"peel3d"})");
  for (int k = 0; k < 40; ++k) {
    auto m = c->read(std::chrono::seconds(5));
    ASSERT_TRUE(m && !m->binary);
    auto parsed = protocol::parse_server_message(m->data);
    if (std::holds_alternative<Ready>(parsed)) ++ready;
    if (auto* e = std::get_if<ErrorReply>(&parsed)) {
      EXPECT_EQ(e->code, "too_fast");
      ++too_fast;
    }
  }
  EXPECT_GE(ready, 15);  // the burst (and what refilled meanwhile)
  EXPECT_LE(ready, 20);
  EXPECT_EQ(ready + too_fast, 40);
  // The settings in force stay, and a little later another switch is taken.
  usleep(600000);
  c->send_text(R"({"type":"model","model":"cylinder"})");
  EXPECT_EQ(expect_ready(*c).model, "cylinder");
}

TEST_F(InProcess, AGrabPaddedPastTheLimitIsTooLargeNotAFrame) {
  auto c = connect_hello();
  std::string padded = grab(7, 0.1, 0.02);
  padded.insert(padded.size() - 1, std::string(16 * 1024 - padded.size() - 64, ' '));
  ASSERT_GT(padded.size(), protocol::kMaxControlMessageBytes);
  c->send_text(padded);
  EXPECT_EQ(expect_error(*c).code, "too_large");
  c->send_text(grab(8, 0.1, 0.02));
  EXPECT_EQ(expect_frame(*c).seq, 8u);
}

// ---------------------------------------------------------------- static files

TEST_F(InProcess, StaticFilesWithContentTypes) {
  const std::vector<std::pair<std::string, std::string>> cases{{"/", "text/html"},
                                                               {"/index.html", "text/html"},
                                                               {"/app.mjs", "text/javascript"},
                                                               {"/old.js", "text/javascript"},
                                                               {"/data.json", "application/json"},
                                                               {"/icon.svg", "image/svg+xml"},
                                                               {"/m.wasm", "application/wasm"},
                                                               {"/s.css", "text/css"},
                                                               {"/p.png", "image/png"},
                                                               {"/p.jpg", "image/jpeg"},
                                                               {"/sub/", "text/html"},
                                                               {"/sub", "text/html"},
                                                               {"/inner.mjs", "text/javascript"},
                                                               {"/app.mjs?v=3", "text/javascript"}};
  for (const auto& [target, type] : cases) {
    SCOPED_TRACE(target);
    const auto r = test::http_get(port, target);
    EXPECT_EQ(r.status, 200);
    EXPECT_NE(r.head.find("Content-Type: " + type), std::string::npos) << r.head;
  }
  EXPECT_EQ(test::http_get(port, "/").body, "<!doctype html><title>book</title>");
  const auto head = test::http_get(port, "/app.mjs", "HEAD");
  EXPECT_EQ(head.status, 200);
  EXPECT_NE(head.head.find("Content-Length: 19"), std::string::npos) << head.head;
  EXPECT_TRUE(head.body.empty());
  for (const char* method : {"POST", "PUT", "DELETE", "OPTIONS", "PATCH"}) {
    const auto r = test::http_get(port, "/index.html", method);
    EXPECT_EQ(r.status, 405) << method;
    EXPECT_NE(r.head.find("Allow: GET, HEAD"), std::string::npos);
  }
  EXPECT_EQ(test::http_get(port, "/missing.js").status, 404);
  const auto health = test::http_get(port, "/healthz");
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(health.body, "ok\n");
}

TEST_F(InProcess, PathTraversalIsRefused) {
  std::string absolute = "/";  // the secret's absolute path as a target
  absolute += web.dir.string();
  absolute += "/secret.txt";
  const std::vector<std::string> attacks{"/../secret.txt",
                                         "/%2e%2e/secret.txt",
                                         "/%2E%2E/secret.txt",
                                         "/.%2e/secret.txt",
                                         "/%2e%2e%2fsecret.txt",
                                         "/..%2fsecret.txt",
                                         "/sub/../../secret.txt",
                                         "/sub/%2e%2e/%2e%2e/secret.txt",
                                         "/..\\secret.txt",
                                         "/%5c..%5csecret.txt",
                                         "/%2e%2e%5csecret.txt",
                                         "/escape.txt",
                                         "/outside/secret.txt",
                                         "/%00",
                                         "/index.html%00.txt",
                                         "//secret.txt",
                                         "/%2fsecret.txt",
                                         "/%2F..%2Fsecret.txt",
                                         "secret.txt",
                                         "http://127.0.0.1/../secret.txt",
                                         "/%",
                                         "/%zz",
                                         "/./index.html",
                                         "/sub/./../../secret.txt",
                                         absolute};
  for (const auto& target : attacks) {
    SCOPED_TRACE(target);
    const auto r = test::http_get(port, target);
    EXPECT_TRUE(r.status == 400 || r.status == 403 || r.status == 404) << r.status;
    EXPECT_EQ(r.body.find("TOPSECRET"), std::string::npos);
  }
}

TEST_F(InProcess, MetricsInPrometheusFormat) {
  auto c = connect_hello();
  c->send_text(grab(1, 0.1, 0.02));
  (void)expect_frame(*c);
  c->send_text("{");
  (void)expect_error(*c);
  const auto r = test::http_get(port, "/metrics");
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.head.find("text/plain; version=0.0.4"), std::string::npos);
  for (const char* needle :
       {"# TYPE pageturn_sessions gauge\npageturn_sessions 1\n", "pageturn_frames_sent_total 1\n",
        "pageturn_grabs_stale_total ", "pageturn_bytes_sent_total{kind=\"geometry\"} ",
        "pageturn_errors_total{code=\"bad_json\"} 1\n",
        "pageturn_pose_seconds_count{model=\"cone\"} 1\n",
        "pageturn_pose_seconds_bucket{model=\"cone\",le=\"+Inf\"} 1\n"})
    EXPECT_NE(r.body.find(needle), std::string::npos) << needle;
}

// ---------------------------------------------------------------- the real binary

TEST(ServeProcess, SigtermClosesSessionsWithGoingAwayAndExits) {
  test::ServeProcess proc({"--web-root", test::source_dir() + "/web", "--log-level", "warn"});
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int k = 0; k < 4; ++k) {
    clients.push_back(std::make_unique<WsClient>());
    clients.back()->connect(proc.port());
    clients.back()->send_text(R"({"type":"hello"})");
    (void)expect_ready(*clients.back());
  }
  // Readers that are reading when the signal comes, as browsers are.
  std::vector<std::thread> readers;
  std::vector<int> got(clients.size(), 0);
  for (std::size_t k = 0; k < clients.size(); ++k)
    readers.emplace_back([&, k] { got[k] = clients[k]->read(std::chrono::seconds(5)) ? 2 : 1; });
  usleep(100000);
  std::chrono::milliseconds took{};
  // The limit only keeps a hung server from hanging the test; the time is printed.
  const int status = proc.signal_and_wait(SIGTERM, std::chrono::seconds(5), &took);
  for (auto& t : readers) t.join();
  EXPECT_EQ(status, 0);
  std::cout << "[ figure ] SIGTERM to exit with 4 sessions: " << took.count()
            << " ms (target <= 1000 ms)\n";
  for (std::size_t k = 0; k < clients.size(); ++k) {
    EXPECT_EQ(got[k], 1) << "a message instead of the close";
    EXPECT_EQ(clients[k]->close_code(), 1001);  // going_away
  }
}

TEST(ServeProcess, ReaderThatNeverReadsDoesNotGrowMemory) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer keeps freed blocks in a quarantine (256 MB by default), which
  // would read as growth: measure the server (an ASan build too) without it.
  setenv("ASAN_OPTIONS", "quarantine_size_mb=0:detect_leaks=1", 1);
#endif
  test::ServeProcess proc({"--web-root", test::source_dir() + "/web", "--log-level", "warn"});
  WsClient lazy;
  lazy.connect(proc.port(), "/ws", 4096);
  // Big frames (64 x 64 f32: 49 KB each) fill the socket buffers after a few.
  lazy.send_text(R"({"type":"hello","model":"cone","grid":[64,64],"encoding":"f32"})");
  std::uint32_t seq = 0;
  auto burst = [&](int n) {
    for (int k = 0; k < n; ++k, ++seq)
      lazy.send_text(grab(seq, 0.02 + 0.12 * (seq % 997) / 997.0, 0.01 + 0.1 * (seq % 13) / 13.0));
  };
  auto counter = [&](const std::string& name) {
    const auto metrics = test::http_get(proc.port(), "/metrics").body;
    const auto at = metrics.find("\n" + name + " ");
    return at == std::string::npos ? -1L : std::atol(metrics.c_str() + at + name.size() + 2);
  };
  // Waits until the server has handled every grab sent so far.
  auto sync = [&] {
    for (int k = 0; k < 3000 && counter("pageturn_grabs_total") < static_cast<long>(seq); ++k)
      usleep(10000);
    return counter("pageturn_grabs_total");
  };
  burst(3000);
  EXPECT_EQ(sync(), 3000);
  const long before = proc.rss_kb();
  burst(30000);
  EXPECT_EQ(sync(), 33000);
  const long after = proc.rss_kb();
  std::cout << "[ figure ] server RSS after 3,000 unread grabs: " << before
            << " kB, after 33,000: " << after << " kB\n";
  EXPECT_GT(before, 0);
  EXPECT_LT(after - before, 2048) << "the server's memory grew with grabs a reader never read";
  const long stale = counter("pageturn_grabs_stale_total");
  EXPECT_GT(stale, 30000) << "grabs were not dropped as stale";
  // The server still serves everyone else.
  WsClient probe;
  probe.connect(proc.port());
  probe.send_text(R"({"type":"hello"})");
  (void)expect_ready(probe);
  probe.send_text(grab(1, 0.1, 0.02));
  EXPECT_EQ(expect_frame(probe).seq, 1u);
  std::cout << "[ figure ] grabs dropped as stale: " << stale << " of 33,000\n";
}

}  // namespace
}  // namespace pageturn
