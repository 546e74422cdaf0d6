#include "protocol/frame.hpp"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

namespace pageturn::protocol {
namespace {

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559,
              "the frame format needs IEEE 754 binary32 floats");

/// Largest |coordinate| a frame carries (metres): far beyond any page, well inside
/// float range, so that a pose that passes this check never becomes inf in f32.
constexpr double kMaxCoordinate = 1.0e6;

// Little-endian stores and loads: plain copies on a little-endian host (the
// compiler merges them into single moves), byte by byte elsewhere.
constexpr bool kLittleHost = std::endian::native == std::endian::little;

inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  if constexpr (kLittleHost) {
    std::memcpy(p, &v, 2);
  } else {
    p[0] = static_cast<std::uint8_t>(v);
    p[1] = static_cast<std::uint8_t>(v >> 8);
  }
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  if constexpr (kLittleHost) {
    std::memcpy(p, &v, 4);
  } else {
    p[0] = static_cast<std::uint8_t>(v);
    p[1] = static_cast<std::uint8_t>(v >> 8);
    p[2] = static_cast<std::uint8_t>(v >> 16);
    p[3] = static_cast<std::uint8_t>(v >> 24);
  }
}
inline void put_f32(std::uint8_t* p, float v) { put_u32(p, std::bit_cast<std::uint32_t>(v)); }
inline std::uint16_t get_u16(const std::uint8_t* p) {
  if constexpr (kLittleHost) {
    std::uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
  } else {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
  }
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  if constexpr (kLittleHost) {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
  } else {
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  }
}
inline float get_f32(const std::uint8_t* p) { return std::bit_cast<float>(get_u32(p)); }

/// The f32 offset and scale of one q16 axis: offset rounded down and scale rounded
/// up so that [offset, offset + 65535·scale] ⊇ [lo, hi] in exact arithmetic.
struct Axis {
  float offset = 0;
  float scale = 0;
};

Axis q16_axis(double lo, double hi) {
  Axis a;
  a.offset = static_cast<float>(lo);
  if (static_cast<double>(a.offset) > lo)
    a.offset = std::nextafter(a.offset, -std::numeric_limits<float>::infinity());
  const double base = a.offset;
  if (hi <= base) return a;  // every value equals the offset: scale 0
  a.scale = static_cast<float>((hi - base) / kQ16Steps);
  while (base + kQ16Steps * static_cast<double>(a.scale) < hi)
    a.scale = std::nextafter(a.scale, std::numeric_limits<float>::infinity());
  return a;
}

/// Nearest step (ties up), clamped to 0..65535: truncation of a non-negative
/// value + 0.5 (cheaper than nearbyint, which is a library call here).
inline std::uint16_t round_step(double steps) {
  // max/min rather than clamp: branch-free minsd/maxsd.
  return static_cast<std::uint16_t>(std::min(std::max(steps + 0.5, 0.0), kQ16Steps + 0.25));
}

inline std::uint16_t quantize(double v, double offset, double inverse_scale) {
  return round_step((v - offset) * inverse_scale);
}

inline std::uint16_t quantize_unit(double u) { return round_step(u * kQ16Steps); }

std::size_t bytes_per_point(Encoding e) { return e == Encoding::f32 ? 12 : 6; }
std::size_t bytes_per_uv(Encoding e) { return e == Encoding::f32 ? 8 : 4; }

/// Bounding box of points; false if any coordinate is non-finite or absurd.
/// std::min/max skip NaN, so a running sum (NaN and inf propagate) catches those.
template <class Visit>
bool bounding_box(Visit&& each_point, Vec3& lo, Vec3& hi) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  lo = {inf, inf, inf};
  hi = {-inf, -inf, -inf};
  double sum = 0;
  each_point([&](const Vec3& p) {
    sum += p.x + p.y + p.z;
    lo.x = std::min(lo.x, p.x);
    lo.y = std::min(lo.y, p.y);
    lo.z = std::min(lo.z, p.z);
    hi.x = std::max(hi.x, p.x);
    hi.y = std::max(hi.y, p.y);
    hi.z = std::max(hi.z, p.z);
  });
  // !(a <= b) is also true for NaN.
  const auto within = [](double v) { return std::abs(v) <= kMaxCoordinate; };
  return std::isfinite(sum) && within(lo.x) && within(lo.y) && within(lo.z) && within(hi.x) &&
         within(hi.y) && within(hi.z);
}

/// Writes points (f32 or q16) starting at @p p; returns the end.
template <class Visit>
std::uint8_t* write_points(std::uint8_t* p, Visit&& each_point, Encoding encoding,
                           const std::array<Axis, 3>& axes) {
  if (encoding == Encoding::f32) {
    each_point([&](const Vec3& v) {
      put_f32(p, static_cast<float>(v.x));
      put_f32(p + 4, static_cast<float>(v.y));
      put_f32(p + 8, static_cast<float>(v.z));
      p += 12;
    });
    return p;
  }
  double off[3], inv[3];
  for (int k = 0; k < 3; ++k) {
    off[k] = axes[k].offset;
    inv[k] = axes[k].scale > 0 ? 1.0 / static_cast<double>(axes[k].scale) : 0.0;
  }
  each_point([&](const Vec3& v) {
    put_u16(p, quantize(v.x, off[0], inv[0]));
    put_u16(p + 2, quantize(v.y, off[1], inv[1]));
    put_u16(p + 4, quantize(v.z, off[2], inv[2]));
    p += 6;
  });
  return p;
}

ProtocolError encode_error(ErrorCode code, std::string message, std::uint32_t seq,
                           std::vector<std::uint8_t>& out) {
  out.clear();
  return ProtocolError{code, std::move(message), seq};
}

ProtocolError bad_frame(std::string message) {
  return ProtocolError{ErrorCode::bad_message, "bad geometry frame: " + std::move(message),
                       std::nullopt};
}

}  // namespace

std::size_t grid_frame_bytes(std::uint32_t point_count, Encoding encoding) {
  return kFrameHeaderBytes + point_count * bytes_per_point(encoding);
}

std::optional<ProtocolError> encode_frame(const Pose& pose, std::uint32_t seq, Encoding encoding,
                                          std::vector<std::uint8_t>& out,
                                          const EncodeOptions& options) {
  if (encoding != Encoding::f32 && encoding != Encoding::q16)
    return encode_error(ErrorCode::internal, "unknown encoding", seq, out);
  if (!std::isfinite(pose.progress))
    return encode_error(ErrorCode::model_failed, "pose progress is not finite", seq, out);
  if (pose.crease.present && !(finite(pose.crease.from) && finite(pose.crease.to)))
    return encode_error(ErrorCode::model_failed, "pose crease is not finite", seq, out);

  FrameKind kind;
  std::uint16_t h12 = 0, h14 = 0;
  std::uint32_t point_count = 0;
  std::size_t polygon_count = 0;
  if (pose.kind == PoseKind::polygons) {
    kind = FrameKind::polygons;
    polygon_count = pose.polygons.size();
    if (polygon_count > kMaxFramePolygons)
      return encode_error(ErrorCode::internal, "too many polygons for a frame", seq, out);
    std::size_t total = 0;
    for (const Polygon& poly : pose.polygons) {
      if (poly.uv.size() != poly.points.size())
        return encode_error(ErrorCode::internal, "polygon uv and point counts differ", seq, out);
      if (poly.points.size() > 0xFFFF)
        return encode_error(ErrorCode::internal, "polygon has too many points", seq, out);
      for (const Vec2& t : poly.uv)
        if (!(t.x >= -1e-9 && t.x <= 1 + 1e-9 && t.y >= -1e-9 && t.y <= 1 + 1e-9))
          return encode_error(ErrorCode::model_failed, "texture coordinate outside [0, 1]", seq,
                              out);
      total += poly.points.size();
    }
    if (total > kMaxFramePoints)
      return encode_error(ErrorCode::internal, "too many points for a frame", seq, out);
    point_count = static_cast<std::uint32_t>(total);
    h12 = static_cast<std::uint16_t>(polygon_count);
  } else {
    const Grid& g = pose.grid;
    if (g.nx < kMinGridSide || g.ny < kMinGridSide || g.nx > kMaxGridSide || g.ny > kMaxGridSide ||
        pose.vertices.size() != static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny))
      return encode_error(ErrorCode::internal, "pose grid and vertex count disagree", seq, out);
    const bool profile = pose.rows_identical && options.allow_profile;
    kind = profile ? FrameKind::profile : FrameKind::grid;
    point_count = static_cast<std::uint32_t>(profile ? g.nx : g.nx * g.ny);
    h12 = static_cast<std::uint16_t>(g.nx);
    h14 = static_cast<std::uint16_t>(g.ny);
  }

  // The points sent, in payload order.
  auto each_point = [&](auto&& f) {
    if (kind == FrameKind::polygons) {
      for (const Polygon& poly : pose.polygons)
        for (const Vec3& v : poly.points) f(v);
    } else {
      for (std::uint32_t k = 0; k < point_count; ++k) f(pose.vertices[k]);
    }
  };

  Vec3 lo, hi;
  if (!bounding_box(each_point, lo, hi))
    return encode_error(ErrorCode::model_failed, "pose has non-finite or absurd coordinates", seq,
                        out);

  std::array<Axis, 3> axes{};
  if (encoding == Encoding::q16 && point_count > 0) {
    axes[0] = q16_axis(lo.x, hi.x);
    axes[1] = q16_axis(lo.y, hi.y);
    axes[2] = q16_axis(lo.z, hi.z);
  } else if (encoding == Encoding::f32) {
    for (Axis& a : axes) a = Axis{0.0f, 1.0f};
  }

  const std::size_t table = kind == FrameKind::polygons ? 4 * polygon_count : 0;
  const std::size_t uv_bytes =
      kind == FrameKind::polygons ? point_count * bytes_per_uv(encoding) : 0;
  out.resize(kFrameHeaderBytes + table + point_count * bytes_per_point(encoding) + uv_bytes);
  std::uint8_t* p = out.data();

  std::memcpy(p, kFrameMagic.data(), 4);
  p[4] = static_cast<std::uint8_t>(kProtocolVersion);
  p[5] = static_cast<std::uint8_t>(kind);
  p[6] = static_cast<std::uint8_t>(encoding);
  std::uint8_t flags = 0;
  if (pose.target.corner == Corner::top) flags |= kFlagTopCorner;
  if (pose.crease.present) flags |= kFlagCrease;
  p[7] = flags;
  put_u32(p + 8, seq);
  put_u16(p + 12, h12);
  put_u16(p + 14, h14);
  put_u32(p + 16, point_count);
  put_f32(p + 20, static_cast<float>(pose.progress));
  for (int k = 0; k < 3; ++k) {
    put_f32(p + 24 + 4 * k, axes[k].offset);
    put_f32(p + 36 + 4 * k, axes[k].scale);
  }
  if (pose.crease.present) {
    put_f32(p + 48, static_cast<float>(pose.crease.from.x));
    put_f32(p + 52, static_cast<float>(pose.crease.from.y));
    put_f32(p + 56, static_cast<float>(pose.crease.to.x));
    put_f32(p + 60, static_cast<float>(pose.crease.to.y));
  } else {
    std::memset(p + 48, 0, 16);
  }
  p += kFrameHeaderBytes;

  if (kind == FrameKind::polygons) {
    for (const Polygon& poly : pose.polygons) {
      p[0] = static_cast<std::uint8_t>(poly.side);
      p[1] = 0;
      put_u16(p + 2, static_cast<std::uint16_t>(poly.points.size()));
      p += 4;
    }
  }
  p = write_points(p, each_point, encoding, axes);
  if (kind == FrameKind::polygons) {
    for (const Polygon& poly : pose.polygons)
      for (const Vec2& t : poly.uv) {
        if (encoding == Encoding::f32) {
          put_f32(p, static_cast<float>(t.x));
          put_f32(p + 4, static_cast<float>(t.y));
          p += 8;
        } else {
          put_u16(p, quantize_unit(t.x));
          put_u16(p + 2, quantize_unit(t.y));
          p += 4;
        }
      }
  }
  return std::nullopt;
}

std::optional<ProtocolError> decode_frame(std::span<const std::uint8_t> bytes, DecodedFrame& f) {
  if (bytes.size() < kFrameHeaderBytes)
    return bad_frame("shorter than the 64-byte header (" + std::to_string(bytes.size()) +
                     " bytes)");
  const std::uint8_t* p = bytes.data();
  if (std::memcmp(p, kFrameMagic.data(), 4) != 0) return bad_frame("magic is not \"PTRN\"");
  f.crease = Crease{};
  f.version = p[4];
  if (f.version != kProtocolVersion)
    return ProtocolError{ErrorCode::unsupported_protocol,
                         "geometry frame of protocol version " + std::to_string(f.version) +
                             "; this build speaks " + std::to_string(kProtocolVersion),
                         std::nullopt};
  if (p[5] > 2) return bad_frame("unknown kind " + std::to_string(p[5]));
  f.kind = static_cast<FrameKind>(p[5]);
  if (p[6] > 1) return bad_frame("unknown encoding " + std::to_string(p[6]));
  f.encoding = static_cast<Encoding>(p[6]);
  f.flags = p[7];
  if (f.flags & ~(kFlagTopCorner | kFlagCrease)) return bad_frame("unknown flag bits");
  f.seq = get_u32(p + 8);
  f.nx = get_u16(p + 12);
  f.ny = get_u16(p + 14);
  f.point_count = get_u32(p + 16);
  f.progress = get_f32(p + 20);
  for (int k = 0; k < 3; ++k) {
    f.offset[k] = get_f32(p + 24 + 4 * k);
    f.scale[k] = get_f32(p + 36 + 4 * k);
  }
  float crease[4];
  for (int k = 0; k < 4; ++k) crease[k] = get_f32(p + 48 + 4 * k);

  if (!std::isfinite(f.progress)) return bad_frame("progress is not finite");
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(f.offset[k]) || !std::isfinite(f.scale[k]))
      return bad_frame("offset or scale is not finite");
    if (f.scale[k] < 0) return bad_frame("negative scale");
    if (f.encoding == Encoding::f32 && (f.offset[k] != 0.0f || f.scale[k] != 1.0f))
      return bad_frame("f32 frames carry offset 0 and scale 1");
  }
  for (float c : crease)
    if (!std::isfinite(c)) return bad_frame("crease is not finite");
  f.crease.present = (f.flags & kFlagCrease) != 0;
  if (f.crease.present) {
    f.crease.from = {crease[0], crease[1]};
    f.crease.to = {crease[2], crease[3]};
  }

  if (f.point_count > kMaxFramePoints) return bad_frame("too many points");
  std::size_t table = 0;
  switch (f.kind) {
    case FrameKind::grid:
      if (f.nx < kMinGridSide || f.ny < kMinGridSide || f.nx > kMaxGridSide || f.ny > kMaxGridSide)
        return bad_frame("grid size out of range");
      if (f.point_count != static_cast<std::uint32_t>(f.nx) * f.ny)
        return bad_frame("point count is not nx*ny");
      break;
    case FrameKind::profile:
      if (f.nx < kMinGridSide || f.ny < kMinGridSide || f.nx > kMaxGridSide || f.ny > kMaxGridSide)
        return bad_frame("grid size out of range");
      if (f.point_count != f.nx) return bad_frame("profile point count is not nx");
      break;
    case FrameKind::polygons:
      if (f.nx > kMaxFramePolygons) return bad_frame("too many polygons");
      if (f.ny != 0) return bad_frame("bytes 14-15 of a polygons frame must be 0");
      table = 4u * f.nx;
      break;
  }
  const std::size_t uv = f.kind == FrameKind::polygons ? bytes_per_uv(f.encoding) : 0;
  const std::size_t expected =
      kFrameHeaderBytes + table + f.point_count * (bytes_per_point(f.encoding) + uv);
  if (bytes.size() != expected)
    return bad_frame("length " + std::to_string(bytes.size()) + " bytes, header implies " +
                     std::to_string(expected));

  const std::uint8_t* q = p + kFrameHeaderBytes;
  if (f.kind != FrameKind::polygons) f.polygons.clear();
  if (f.kind == FrameKind::polygons) {
    std::uint64_t total = 0;
    f.polygons.resize(f.nx);
    for (DecodedPolygon& poly : f.polygons) {
      if (q[0] > 2) return bad_frame("unknown polygon side");
      if (q[1] != 0) return bad_frame("polygon reserved byte is not 0");
      poly.side = static_cast<Side>(q[0]);
      const std::uint16_t n = get_u16(q + 2);
      poly.points.resize(n);
      poly.uv.resize(n);
      total += n;
      q += 4;
    }
    if (total != f.point_count) return bad_frame("polygon table does not sum to the point count");
  }

  f.points.resize(f.point_count);
  for (Vec3& v : f.points) {
    if (f.encoding == Encoding::f32) {
      v = {get_f32(q), get_f32(q + 4), get_f32(q + 8)};
      if (!finite(v)) return bad_frame("non-finite coordinate");
      q += 12;
    } else {
      v = {f.offset[0] + static_cast<double>(f.scale[0]) * get_u16(q),
           f.offset[1] + static_cast<double>(f.scale[1]) * get_u16(q + 2),
           f.offset[2] + static_cast<double>(f.scale[2]) * get_u16(q + 4)};
      q += 6;
    }
  }
  if (f.kind == FrameKind::polygons) {
    std::size_t k = 0;
    for (DecodedPolygon& poly : f.polygons) {
      for (std::size_t m = 0; m < poly.points.size(); ++m, ++k) poly.points[m] = f.points[k];
      for (Vec2& t : poly.uv) {
        if (f.encoding == Encoding::f32) {
          t = {get_f32(q), get_f32(q + 4)};
          if (!finite(t)) return bad_frame("non-finite texture coordinate");
          q += 8;
        } else {
          t = {get_u16(q) / kQ16Steps, get_u16(q + 2) / kQ16Steps};
          q += 4;
        }
      }
    }
  }
  return std::nullopt;
}

std::variant<DecodedFrame, ProtocolError> decode_frame(std::span<const std::uint8_t> bytes) {
  DecodedFrame f;
  if (auto error = decode_frame(bytes, f)) return std::move(*error);
  return f;
}

std::vector<Vec3> DecodedFrame::grid_vertices(double height) const {
  std::vector<Vec3> out;
  if (kind == FrameKind::grid) return points;
  if (kind != FrameKind::profile || ny < 2) return out;
  out.resize(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j) {
    const double y = height * j / (ny - 1);
    for (int i = 0; i < nx; ++i)
      out[static_cast<std::size_t>(j) * nx + i] = {points[i].x, y, points[i].z};
  }
  return out;
}

double q16_error_bound(double lo, double hi) {
  const Axis a = q16_axis(lo, hi);
  const double step = a.scale;
  // Half a step, plus double rounding of the product and sum in the decoder.
  const double magnitude = std::abs(static_cast<double>(a.offset)) + kQ16Steps * step;
  return 0.5 * step + 4 * DBL_EPSILON * magnitude;
}

bool same_geometry(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  if (a.size() != b.size() || a.size() < kFrameHeaderBytes) return false;
  return std::memcmp(a.data(), b.data(), 8) == 0 &&
         std::memcmp(a.data() + 12, b.data() + 12, a.size() - 12) == 0;
}

}  // namespace pageturn::protocol
