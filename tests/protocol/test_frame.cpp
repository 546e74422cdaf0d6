// Binary geometry frames: decode(encode(pose)) equals the pose for every live
// model, both encodings and every kind; the q16 error bound; no NaN ever
// encoded; malformed frames refused with their code (protocol/PROTOCOL.md).

#include "protocol/frame.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "models/core/model.hpp"
#include "models/registry.hpp"

namespace pageturn::protocol {
namespace {

std::vector<Pointer> sample_pointers(const Sheet& s) {
  std::vector<Pointer> out;
  for (Corner c : {Corner::bottom, Corner::top})
    for (double fx : {1.0, 0.7, 0.3, 0.0, -0.5, -1.0})
      for (double fy : {0.0, 0.1, 0.4})
        out.push_back({fx * s.width, c == Corner::bottom ? fy * s.height : (1 - fy) * s.height, c});
  return out;
}

const DecodedFrame& expect_frame(const std::variant<DecodedFrame, ProtocolError>& r) {
  static const DecodedFrame empty;
  if (const auto* e = std::get_if<ProtocolError>(&r)) {
    ADD_FAILURE() << "decode refused: " << to_string(e->code) << ": " << e->message;
    return empty;
  }
  return std::get<DecodedFrame>(r);
}

/// Points a pose sends, in payload order (the profile is the first row).
std::vector<Vec3> sent_points(const Pose& pose, bool profile) {
  if (pose.kind == PoseKind::polygons) {
    std::vector<Vec3> out;
    for (const Polygon& p : pose.polygons) out.insert(out.end(), p.points.begin(), p.points.end());
    return out;
  }
  if (profile) return {pose.vertices.begin(), pose.vertices.begin() + pose.grid.nx};
  return pose.vertices;
}

struct Box {
  Vec3 lo, hi;
};
Box box_of(const std::vector<Vec3>& pts) {
  Box b{pts[0], pts[0]};
  for (const Vec3& p : pts) {
    b.lo = {std::min(b.lo.x, p.x), std::min(b.lo.y, p.y), std::min(b.lo.z, p.z)};
    b.hi = {std::max(b.hi.x, p.x), std::max(b.hi.y, p.y), std::max(b.hi.z, p.z)};
  }
  return b;
}

/// Checks decoded points against the pose's: f32 exactly float(v), q16 within
/// the per-axis bound of the pose's bounding box.
void expect_points_match(const std::vector<Vec3>& want, const std::vector<Vec3>& got,
                         Encoding enc) {
  ASSERT_EQ(want.size(), got.size());
  const Box b = box_of(want);
  const Vec3 bound{q16_error_bound(b.lo.x, b.hi.x), q16_error_bound(b.lo.y, b.hi.y),
                   q16_error_bound(b.lo.z, b.hi.z)};
  for (std::size_t k = 0; k < want.size(); ++k) {
    if (enc == Encoding::f32) {
      ASSERT_EQ(got[k].x, static_cast<double>(static_cast<float>(want[k].x))) << k;
      ASSERT_EQ(got[k].y, static_cast<double>(static_cast<float>(want[k].y))) << k;
      ASSERT_EQ(got[k].z, static_cast<double>(static_cast<float>(want[k].z))) << k;
    } else {
      ASSERT_LE(std::abs(got[k].x - want[k].x), bound.x) << k;
      ASSERT_LE(std::abs(got[k].y - want[k].y), bound.y) << k;
      ASSERT_LE(std::abs(got[k].z - want[k].z), bound.z) << k;
    }
  }
}

void expect_round_trip(const Pose& pose, Encoding enc, bool allow_profile, std::uint32_t seq,
                       const Sheet& sheet) {
  std::vector<std::uint8_t> buf;
  const auto err = encode_frame(pose, seq, enc, buf, EncodeOptions{allow_profile});
  ASSERT_FALSE(err) << err->message;
  const auto decoded = decode_frame(buf);
  const DecodedFrame& f = expect_frame(decoded);
  const bool profile = pose.kind == PoseKind::grid && pose.rows_identical && allow_profile;
  EXPECT_EQ(f.version, kProtocolVersion);
  EXPECT_EQ(f.encoding, enc);
  EXPECT_EQ(f.seq, seq);
  EXPECT_EQ(f.corner(), pose.target.corner);
  EXPECT_EQ(f.progress, static_cast<float>(pose.progress));
  EXPECT_EQ(f.crease.present, pose.crease.present);
  if (pose.crease.present) {
    EXPECT_EQ(f.crease.from.x, static_cast<float>(pose.crease.from.x));
    EXPECT_EQ(f.crease.to.y, static_cast<float>(pose.crease.to.y));
  }
  const std::vector<Vec3> want = sent_points(pose, profile);
  EXPECT_EQ(f.point_count, want.size());
  expect_points_match(want, f.points, enc);

  if (pose.kind == PoseKind::polygons) {
    EXPECT_EQ(f.kind, FrameKind::polygons);
    ASSERT_EQ(f.polygons.size(), pose.polygons.size());
    for (std::size_t p = 0; p < pose.polygons.size(); ++p) {
      const Polygon& a = pose.polygons[p];
      const DecodedPolygon& b = f.polygons[p];
      EXPECT_EQ(b.side, a.side);
      ASSERT_EQ(b.points.size(), a.points.size());
      ASSERT_EQ(b.uv.size(), a.uv.size());
      for (std::size_t k = 0; k < a.uv.size(); ++k) {
        const double tol = enc == Encoding::f32 ? 1e-7 : 0.5 / kQ16Steps + 1e-12;
        EXPECT_LE(std::abs(b.uv[k].x - a.uv[k].x), tol);
        EXPECT_LE(std::abs(b.uv[k].y - a.uv[k].y), tol);
      }
    }
    EXPECT_TRUE(f.grid_vertices(sheet.height).empty());
  } else {
    EXPECT_EQ(f.kind, profile ? FrameKind::profile : FrameKind::grid);
    EXPECT_EQ(f.nx, pose.grid.nx);
    EXPECT_EQ(f.ny, pose.grid.ny);
    // The full grid, rebuilt from a profile if need be, matches every vertex.
    const std::vector<Vec3> full = f.grid_vertices(sheet.height);
    ASSERT_EQ(full.size(), pose.vertices.size());
    if (profile) {
      const Box b = box_of(want);
      const double bx = enc == Encoding::q16 ? q16_error_bound(b.lo.x, b.hi.x) : 1e-7;
      const double bz = enc == Encoding::q16 ? q16_error_bound(b.lo.z, b.hi.z) : 1e-7;
      for (std::size_t k = 0; k < full.size(); ++k) {
        ASSERT_LE(std::abs(full[k].x - pose.vertices[k].x), bx) << k;
        ASSERT_LE(std::abs(full[k].y - pose.vertices[k].y), 1e-12) << k;
        ASSERT_LE(std::abs(full[k].z - pose.vertices[k].z), bz) << k;
      }
    }
  }
}

TEST(Frame, EveryLiveModelRoundTripsInEveryEncodingAndKind) {
  const Sheet sheet;
  for (std::string_view name : model_names()) {
    if (!is_live_model(name)) continue;
    for (Grid grid : {Grid{16, 24}, Grid{2, 2}, Grid{7, 3}}) {
      auto model = make_model(name, ModelOptions{sheet, grid});
      Pose pose;
      std::uint32_t seq = 1;
      for (const Pointer& p : sample_pointers(sheet)) {
        model->pose(p, pose);
        for (Encoding enc : {Encoding::f32, Encoding::q16})
          for (bool allow_profile : {true, false}) {
            SCOPED_TRACE(std::string(name) + " " + std::string(to_string(enc)) + " pointer " +
                         std::to_string(p.x) + "," + std::to_string(p.y) +
                         (allow_profile ? " profile allowed" : ""));
            expect_round_trip(pose, enc, allow_profile, seq++ * 2654435761u, sheet);
          }
      }
    }
  }
}

TEST(Frame, CylinderIsSentAsOneProfileRowAndPeel2dAsPolygons) {
  const Sheet sheet;
  Pose pose;
  std::vector<std::uint8_t> buf;
  auto cyl = make_model("cylinder", ModelOptions{});
  cyl->pose({0.05, 0.02, Corner::bottom}, pose);
  ASSERT_TRUE(pose.rows_identical);
  ASSERT_FALSE(encode_frame(pose, 1, Encoding::q16, buf));
  EXPECT_EQ(buf[5], static_cast<std::uint8_t>(FrameKind::profile));
  EXPECT_EQ(buf.size(), grid_frame_bytes(16, Encoding::q16));
  EXPECT_EQ(buf.size(), 64u + 16u * 6u);

  auto cone = make_model("cone", ModelOptions{});
  cone->pose({0.05, 0.02, Corner::bottom}, pose);
  ASSERT_FALSE(encode_frame(pose, 1, Encoding::q16, buf));
  EXPECT_EQ(buf[5], static_cast<std::uint8_t>(FrameKind::grid));
  EXPECT_EQ(buf.size(), 64u + 16u * 24u * 6u);  // 2,368 bytes for the default grid

  auto peel = make_model("peel2d", ModelOptions{});
  peel->pose({0.05, 0.02, Corner::bottom}, pose);
  ASSERT_FALSE(encode_frame(pose, 1, Encoding::f32, buf));
  EXPECT_EQ(buf[5], static_cast<std::uint8_t>(FrameKind::polygons));
}

TEST(Frame, KnownBytesOfASmallFrame) {
  // The example of PROTOCOL.md: a 2x2 grid, q16, seq 7, at rest on a 0.15 x 0.22 page.
  Pose pose;
  pose.grid = {2, 2};
  pose.vertices = rest_positions(Sheet{}, pose.grid);
  pose.target.corner = Corner::bottom;
  std::vector<std::uint8_t> buf;
  ASSERT_FALSE(encode_frame(pose, 7, Encoding::q16, buf));
  const std::vector<std::uint8_t> expected = {
      0x50, 0x54, 0x52, 0x4e, 0x01, 0x00, 0x01, 0x00,  // "PTRN", v1, grid, q16, flags 0
      0x07, 0x00, 0x00, 0x00, 0x02, 0x00, 0x02, 0x00,  // seq 7, nx 2, ny 2
      0x04, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // P 4, progress 0.0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // offset x 0, y 0
      0x00, 0x00, 0x00, 0x00,                          // offset z 0
      0x34, 0x9a, 0x19, 0x36,                          // scale x = 0.15/65535 rounded up
      0x90, 0x48, 0x61, 0x36,                          // scale y = 0.22/65535 rounded up
      0x00, 0x00, 0x00, 0x00,                          // scale z 0 (flat)
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // no crease
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // (0, 0, 0)
      0xff, 0xff, 0x00, 0x00, 0x00, 0x00,  // (W, 0, 0)
      0x00, 0x00, 0xff, 0xff, 0x00, 0x00,  // (0, H, 0)
      0xff, 0xff, 0xff, 0xff, 0x00, 0x00,  // (W, H, 0)
  };
  EXPECT_EQ(buf, expected);
  std::string hex;
  for (std::uint8_t b : buf) {
    char s[4];
    std::snprintf(s, sizeof s, "%02x ", b);
    hex += s;
  }
  RecordProperty("hex", hex);
  const auto decoded = decode_frame(buf);
  const DecodedFrame& f = expect_frame(decoded);
  EXPECT_NEAR(f.points[3].x, 0.15, 1.2e-6);
  EXPECT_NEAR(f.points[3].y, 0.22, 1.7e-6);
}

TEST(Frame, KnownBytesOfARestingPeel2dFrame) {
  // The second example of PROTOCOL.md: peel2d at rest (pointer on the corner),
  // f32, seq 1: one front polygon, the whole page, 148 bytes.
  auto model = make_model("peel2d", ModelOptions{});
  Pose pose;
  model->pose({0.15, 0.0, Corner::bottom}, pose);
  std::vector<std::uint8_t> buf;
  ASSERT_FALSE(encode_frame(pose, 1, Encoding::f32, buf));
  const char* hex =
      "50 54 52 4e 01 01 00 00 01 00 00 00 01 00 00 00 "
      "04 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 "
      "00 00 00 00 00 00 80 3f 00 00 80 3f 00 00 80 3f "
      "00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 "
      "00 00 04 00 00 00 00 00 00 00 00 00 00 00 00 00 "
      "9a 99 19 3e 00 00 00 00 00 00 00 00 9a 99 19 3e "
      "ae 47 61 3e 00 00 00 00 00 00 00 00 ae 47 61 3e "
      "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3f "
      "00 00 00 00 00 00 80 3f 00 00 80 3f 00 00 00 00 "
      "00 00 80 3f";
  std::vector<std::uint8_t> expected;
  for (const char* c = hex; *c; c += (c[2] ? 3 : 2))
    expected.push_back(static_cast<std::uint8_t>(std::stoi(std::string(c, 2), nullptr, 16)));
  ASSERT_EQ(expected.size(), 148u);
  EXPECT_EQ(buf, expected);
}

TEST(Frame, Q16ErrorBoundHoldsAndIsTight) {
  std::mt19937_64 rng(42);
  for (auto [lo, hi] : std::vector<std::pair<double, double>>{{-0.15, 0.15},
                                                              {0.0, 0.22},
                                                              {0.0, 0.0954},
                                                              {-0.3, -0.1},
                                                              {1.0, 1.0},
                                                              {0.1, 0.1 + 1e-9},
                                                              {-2.0, 2.0},
                                                              {0.07, 0.0700001}}) {
    const double bound = q16_error_bound(lo, hi);
    // Three points of the box plus many random ones, as the x axis of a grid pose.
    Pose pose;
    pose.grid = {256, 4};
    pose.vertices.resize(1024);
    std::uniform_real_distribution<double> u(lo, hi);
    for (std::size_t k = 0; k < pose.vertices.size(); ++k)
      pose.vertices[k] = {k == 0 ? lo : k == 1 ? hi : u(rng), 0.0, 0.0};
    std::vector<std::uint8_t> buf;
    ASSERT_FALSE(encode_frame(pose, 0, Encoding::q16, buf));
    const auto decoded = decode_frame(buf);
    const DecodedFrame& f = expect_frame(decoded);
    double worst = 0;
    for (std::size_t k = 0; k < f.points.size(); ++k)
      worst = std::max(worst, std::abs(f.points[k].x - pose.vertices[k].x));
    EXPECT_LE(worst, bound) << lo << ".." << hi;
    if (hi - lo > 1e-3) {
      // Random points hit nearly half a step: the bound is not loose.
      EXPECT_GE(worst, 0.9 * bound) << lo << ".." << hi;
      // and half a step is (hi - lo) / 131070 up to float rounding of the scale.
      EXPECT_NEAR(bound, (hi - lo) / (2 * kQ16Steps), 1e-6 * bound);
    }
  }
}

TEST(Frame, Q16ErrorForTheDefaultPageIsAsStatedInProtocolMd) {
  // PROTOCOL.md: every point of a turning W x H page attached to the spine stays
  // within W of its own spine point (the isometry cannot lengthen the straight
  // material line to the spine), so x in [-W, W], z in [0, W], y in [-W, H + W].
  // For 0.15 x 0.22 m the worst-case error per axis is then below
  // 0.0023 mm (x), 0.0040 mm (y), 0.0012 mm (z); a box of the page's own height
  // gives 0.0017 mm.
  const Sheet sheet;
  EXPECT_LT(q16_error_bound(-0.15, 0.15) * 1e3, 0.0023);
  EXPECT_LT(q16_error_bound(-0.15, 0.37) * 1e3, 0.0040);
  EXPECT_LT(q16_error_bound(0.0, 0.15) * 1e3, 0.0012);
  EXPECT_LT(q16_error_bound(0.0, 0.22) * 1e3, 0.0017);
  // The box claim, over a sweep of every live model.
  const double tol = 1e-9;
  for (std::string_view name : model_names()) {
    if (!is_live_model(name)) continue;
    auto model = make_model(name, ModelOptions{sheet, Grid{16, 24}});
    Pose pose;
    for (const Pointer& p : sample_pointers(sheet)) {
      model->pose(p, pose);
      for (const Vec3& v : sent_points(pose, false)) {
        EXPECT_GE(v.x, -sheet.width - tol) << name;
        EXPECT_LE(v.x, sheet.width + tol) << name;
        EXPECT_GE(v.y, -sheet.width - tol) << name;
        EXPECT_LE(v.y, sheet.height + sheet.width + tol) << name;
        EXPECT_GE(v.z, -tol) << name;
        EXPECT_LE(v.z, sheet.width + tol) << name;
      }
    }
  }
}

TEST(Frame, NonFinitePosesAreRefusedNeverEncoded) {
  auto model = make_model("cone", ModelOptions{});
  Pose good;
  model->pose({0.1, 0.02, Corner::bottom}, good);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf, 1e300}) {
    for (Encoding enc : {Encoding::f32, Encoding::q16}) {
      Pose pose = good;
      pose.vertices[37].z = bad;
      std::vector<std::uint8_t> buf(100, 0xAA);
      const auto err = encode_frame(pose, 3, enc, buf);
      ASSERT_TRUE(err);
      EXPECT_EQ(err->code, ErrorCode::model_failed);
      EXPECT_EQ(err->seq, 3u);
      EXPECT_TRUE(buf.empty());
    }
  }
  Pose pose = good;
  pose.progress = nan;
  std::vector<std::uint8_t> buf;
  EXPECT_TRUE(encode_frame(pose, 3, Encoding::q16, buf));
  pose = good;
  pose.crease = {true, {nan, 0}, {0, 0}};
  EXPECT_TRUE(encode_frame(pose, 3, Encoding::q16, buf));
  pose = good;
  pose.vertices.pop_back();  // sizes disagree
  const auto err = encode_frame(pose, 3, Encoding::q16, buf);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->code, ErrorCode::internal);

  auto peel = make_model("peel2d", ModelOptions{});
  peel->pose({0.1, 0.02, Corner::bottom}, pose);
  pose.polygons[0].points[0].x = nan;
  EXPECT_TRUE(encode_frame(pose, 3, Encoding::f32, buf));
  peel->pose({0.1, 0.02, Corner::bottom}, pose);
  pose.polygons[0].uv[0].y = nan;
  EXPECT_TRUE(encode_frame(pose, 3, Encoding::q16, buf));
}

TEST(Frame, WarmBufferIsReusedWithoutReallocation) {
  auto model = make_model("peel3d", ModelOptions{});
  Pose pose;
  std::vector<std::uint8_t> buf;
  model->pose({0.1, 0.02, Corner::bottom}, pose);
  ASSERT_FALSE(encode_frame(pose, 1, Encoding::f32, buf));
  const auto* data = buf.data();
  for (double x : {0.05, 0.0, -0.1}) {
    model->pose({x, 0.03, Corner::top}, pose);
    for (Encoding enc : {Encoding::q16, Encoding::f32}) {
      ASSERT_FALSE(encode_frame(pose, 2, enc, buf));
      EXPECT_EQ(buf.data(), data);
    }
  }
}

TEST(Frame, SameGeometryIgnoresOnlyTheSeq) {
  auto model = make_model("cone", ModelOptions{});
  Pose pose;
  std::vector<std::uint8_t> a, b, c;
  model->pose({0.1, 0.02, Corner::bottom}, pose);
  ASSERT_FALSE(encode_frame(pose, 1, Encoding::q16, a));
  ASSERT_FALSE(encode_frame(pose, 2, Encoding::q16, b));
  EXPECT_NE(a, b);
  EXPECT_TRUE(same_geometry(a, b));
  model->pose({0.09, 0.02, Corner::bottom}, pose);
  ASSERT_FALSE(encode_frame(pose, 1, Encoding::q16, c));
  EXPECT_FALSE(same_geometry(a, c));
  EXPECT_FALSE(same_geometry(a, std::span<const std::uint8_t>(a).first(a.size() - 1)));
}

TEST(Frame, DecodingIntoAReusedFrameGivesTheSameResult) {
  auto peel = make_model("peel2d", ModelOptions{});
  auto cone = make_model("cone", ModelOptions{});
  Pose folded, curled;
  peel->pose({0.1, 0.0, Corner::bottom}, folded);
  cone->pose({0.1, 0.03, Corner::top}, curled);
  ASSERT_TRUE(folded.crease.present);
  std::vector<std::uint8_t> a, b;
  ASSERT_FALSE(encode_frame(folded, 1, Encoding::q16, a));
  ASSERT_FALSE(encode_frame(curled, 2, Encoding::q16, b));
  DecodedFrame reused;
  for (int round = 0; round < 2; ++round) {
    for (const auto* bytes : {&a, &b}) {
      ASSERT_FALSE(decode_frame(*bytes, reused));
      const auto fresh = decode_frame(*bytes);
      const DecodedFrame& f = expect_frame(fresh);
      EXPECT_EQ(reused.kind, f.kind);
      EXPECT_EQ(reused.seq, f.seq);
      EXPECT_EQ(reused.crease.present, f.crease.present);
      EXPECT_EQ(reused.polygons.size(), f.polygons.size());
      ASSERT_EQ(reused.points.size(), f.points.size());
      for (std::size_t k = 0; k < f.points.size(); ++k)
        EXPECT_EQ(reused.points[k].x, f.points[k].x);
    }
  }
  // A refused frame reports its error through the reuse overload too.
  a[4] = 9;
  const auto error = decode_frame(a, reused);
  ASSERT_TRUE(error);
  EXPECT_EQ(error->code, ErrorCode::unsupported_protocol);
}

// --- malformed frames ---

std::vector<std::uint8_t> valid_grid_frame(Encoding enc) {
  auto model = make_model("cone", ModelOptions{Sheet{}, Grid{4, 5}});
  Pose pose;
  model->pose({0.08, 0.03, Corner::bottom}, pose);
  std::vector<std::uint8_t> buf;
  EXPECT_FALSE(encode_frame(pose, 9, enc, buf));
  return buf;
}

std::vector<std::uint8_t> valid_polygon_frame(Encoding enc) {
  auto model = make_model("peel2d", ModelOptions{});
  Pose pose;
  model->pose({0.08, 0.03, Corner::bottom}, pose);
  std::vector<std::uint8_t> buf;
  EXPECT_FALSE(encode_frame(pose, 9, enc, buf));
  return buf;
}

void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
}
void putf(std::vector<std::uint8_t>& b, std::size_t at, float f) {
  std::uint32_t v;
  std::memcpy(&v, &f, 4);
  put32(b, at, v);
}

struct BadFrame {
  const char* what;
  std::vector<std::uint8_t> bytes;
  ErrorCode code = ErrorCode::bad_message;
};

std::vector<BadFrame> bad_frames() {
  const auto g32 = valid_grid_frame(Encoding::f32);
  const auto g16 = valid_grid_frame(Encoding::q16);
  const auto p32 = valid_polygon_frame(Encoding::f32);
  const auto p16 = valid_polygon_frame(Encoding::q16);
  std::vector<BadFrame> t;
  auto add = [&](const char* what, std::vector<std::uint8_t> b, auto&& edit,
                 ErrorCode code = ErrorCode::bad_message) {
    edit(b);
    t.push_back({what, std::move(b), code});
  };
  auto none = [](auto&) {};
  add("empty", {}, none);
  add("header only, truncated", std::vector<std::uint8_t>(g16.begin(), g16.begin() + 63), none);
  add("payload truncated by one byte", g16, [](auto& b) { b.pop_back(); });
  add("one byte too many", g16, [](auto& b) { b.push_back(0); });
  add("polygons truncated", p16, [](auto& b) { b.resize(b.size() - 4); });
  add("bad magic", g16, [](auto& b) { b[0] = 'X'; });
  add(
      "version 2", g16, [](auto& b) { b[4] = 2; }, ErrorCode::unsupported_protocol);
  add(
      "version 0", g16, [](auto& b) { b[4] = 0; }, ErrorCode::unsupported_protocol);
  add("kind 3", g16, [](auto& b) { b[5] = 3; });
  add("encoding 2", g16, [](auto& b) { b[6] = 2; });
  add("unknown flag bit", g16, [](auto& b) { b[7] |= 0x80; });
  add("nx 0", g16, [](auto& b) {
    b[12] = 0;
    b[13] = 0;
  });
  add("nx 1", g16, [](auto& b) {
    b[12] = 1;
    b[13] = 0;
  });
  add("nx 257", g16, [](auto& b) {
    b[12] = 1;
    b[13] = 1;
  });
  add("P not nx*ny", g16, [](auto& b) { put32(b, 16, 21); });
  add("P huge", g16, [](auto& b) { put32(b, 16, 0xFFFFFFFFu); });
  add("grid as profile (P != nx)", g16, [](auto& b) { b[5] = 2; });
  add("grid as polygons", g16, [](auto& b) { b[5] = 1; });
  add("f32 read as q16", g32, [](auto& b) { b[6] = 1; });
  add("NaN progress", g16, [](auto& b) { putf(b, 20, std::nanf("")); });
  add("inf offset", g16, [](auto& b) { putf(b, 28, INFINITY); });
  add("NaN scale", g16, [](auto& b) { putf(b, 40, std::nanf("")); });
  add("negative scale", g16, [](auto& b) { putf(b, 36, -1e-6f); });
  add("f32 scale not 1", g32, [](auto& b) { putf(b, 36, 2.0f); });
  add("f32 offset not 0", g32, [](auto& b) { putf(b, 24, 0.5f); });
  add("NaN crease", g16, [](auto& b) { putf(b, 52, std::nanf("")); });
  add("NaN coordinate in f32 payload", g32,
      [](auto& b) { putf(b, 64 + 12 * 3 + 8, std::nanf("")); });
  add("inf coordinate in f32 payload", g32, [](auto& b) { putf(b, 64, -INFINITY); });
  add("polygon count over the cap", p16, [](auto& b) {
    b[12] = 65;
    b[13] = 0;
  });
  add("polygons with ny != 0", p16, [](auto& b) { b[14] = 1; });
  add("polygon side 3", p16, [](auto& b) { b[64] = 3; });
  add("polygon reserved byte", p16, [](auto& b) { b[65] = 1; });
  add("polygon table sum too small", p16,
      [](auto& b) { b[66] = static_cast<std::uint8_t>(b[66] - 1); });
  add("NaN uv in f32 polygons", p32, [](auto& b) { putf(b, b.size() - 4, std::nanf("")); });
  return t;
}

TEST(Frame, EveryMalformedFrameIsRefusedWithItsCode) {
  for (const BadFrame& bad : bad_frames()) {
    SCOPED_TRACE(bad.what);
    const auto r = decode_frame(bad.bytes);
    ASSERT_TRUE(std::holds_alternative<ProtocolError>(r));
    EXPECT_EQ(to_string(std::get<ProtocolError>(r).code), to_string(bad.code))
        << std::get<ProtocolError>(r).message;
  }
  // The unedited frames decode (the table's edits are what breaks them).
  for (Encoding enc : {Encoding::f32, Encoding::q16}) {
    expect_frame(decode_frame(valid_grid_frame(enc)));
    expect_frame(decode_frame(valid_polygon_frame(enc)));
  }
}

TEST(Frame, GarbledFramesNeverCrashTheDecoder) {
  std::mt19937 rng(7);
  for (Encoding enc : {Encoding::f32, Encoding::q16}) {
    for (const auto& frame : {valid_grid_frame(enc), valid_polygon_frame(enc)}) {
      for (int trial = 0; trial < 3000; ++trial) {
        std::vector<std::uint8_t> b = frame;
        const int flips = 1 + static_cast<int>(rng() % 4);
        for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
        if (rng() % 4 == 0) b.resize(rng() % (b.size() + 8));
        const auto r = decode_frame(b);
        if (const auto* f = std::get_if<DecodedFrame>(&r)) {
          for (const Vec3& v : f->points) ASSERT_TRUE(finite(v));
          ASSERT_EQ(f->points.size(), f->point_count);
        }
      }
    }
  }
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint8_t> b(rng() % 200);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    if (b.size() >= 4 && trial % 2) std::memcpy(b.data(), kFrameMagic.data(), 4);
    (void)decode_frame(b);
  }
}

}  // namespace
}  // namespace pageturn::protocol
