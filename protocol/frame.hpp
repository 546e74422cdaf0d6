#pragma once
/// @file The binary geometry frame (protocol/PROTOCOL.md, "Binary geometry
/// frames"): a 64-byte little-endian header and the positions of one pose, as
/// f32 or as 16-bit values quantized to the pose's bounding box. encode_frame()
/// is the server's hot path (no JSON, no allocation once the buffer is warm);
/// decode_frame() validates everything and is used by tests and the load
/// generator.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include "models/core/mesh.hpp"
#include "models/core/pointer.hpp"
#include "models/core/pose.hpp"
#include "models/core/vec.hpp"
#include "protocol/messages.hpp"

namespace pageturn::protocol {

/// "PTRN" at byte 0 of every frame.
inline constexpr std::array<std::uint8_t, 4> kFrameMagic = {0x50, 0x54, 0x52, 0x4E};
inline constexpr std::size_t kFrameHeaderBytes = 64;
/// Largest point count of one frame (a kMaxGridSide² grid).
inline constexpr std::uint32_t kMaxFramePoints =
    static_cast<std::uint32_t>(kMaxGridSide) * static_cast<std::uint32_t>(kMaxGridSide);
/// Largest polygon count of one frame (peel2d gives at most 3).
inline constexpr std::uint16_t kMaxFramePolygons = 64;
/// Number of quantization steps of q16: values q = 0..65535.
inline constexpr double kQ16Steps = 65535.0;

/// Byte 5 of the header.
enum class FrameKind : std::uint8_t { grid = 0, polygons = 1, profile = 2 };

/// Bits of byte 7 of the header.
inline constexpr std::uint8_t kFlagTopCorner = 0x01;  ///< the top corner is held
inline constexpr std::uint8_t kFlagCrease = 0x02;     ///< crease[4] is meaningful

struct EncodeOptions {
  /// Send one profile row (kind profile) for poses with rows_identical.
  bool allow_profile = true;
};

/// Encodes @p pose as one frame answering grab @p seq into @p out (resized; its
/// capacity is reused, so a warm buffer means no allocation). Grid poses give
/// kind grid (or profile when pose.rows_identical and options allow), peel2d's
/// polygons kind polygons. Never emits NaN or infinity: a non-finite pose, a pose
/// whose counts do not fit the header or exceed kMaxFramePoints/kMaxFramePolygons,
/// or inconsistent vertices/grid sizes return an error (ErrorCode::model_failed or
/// internal) and leave @p out empty.
std::optional<ProtocolError> encode_frame(const Pose& pose, std::uint32_t seq, Encoding encoding,
                                          std::vector<std::uint8_t>& out,
                                          const EncodeOptions& options = {});

/// Size in bytes encode_frame() produces for a grid of @p point_count points
/// (kinds grid and profile).
std::size_t grid_frame_bytes(std::uint32_t point_count, Encoding encoding);

/// One decoded polygon (kind polygons).
struct DecodedPolygon {
  Side side = Side::front;
  std::vector<Vec3> points;
  std::vector<Vec2> uv;
};

/// A frame decoded and dequantized (values as doubles: offset + scale·q computed
/// in double precision from the header's f32 offset and scale).
struct DecodedFrame {
  std::uint8_t version = 0;
  FrameKind kind = FrameKind::grid;
  Encoding encoding = Encoding::f32;
  std::uint8_t flags = 0;
  std::uint32_t seq = 0;
  std::uint16_t nx = 0;  ///< grid/profile; polygon count for polygons
  std::uint16_t ny = 0;  ///< grid/profile; 0 for polygons
  std::uint32_t point_count = 0;
  float progress = 0;
  std::array<float, 3> offset{};
  std::array<float, 3> scale{};
  Crease crease;  ///< present iff flags & kFlagCrease
  Corner corner() const { return (flags & kFlagTopCorner) ? Corner::top : Corner::bottom; }
  std::vector<Vec3> points;              ///< all P points in payload order
  std::vector<DecodedPolygon> polygons;  ///< kind polygons (points split per polygon)
  /// The full nx·ny grid in grid order: the points for kind grid; for kind
  /// profile, vertex (i, j) = (x_i, height·j/(ny−1), z_i). Empty for polygons.
  std::vector<Vec3> grid_vertices(double height) const;
};

/// Decodes and validates a frame: magic, version == kProtocolVersion, kind,
/// encoding, known flag bits, counts within bounds and consistent with each other
/// (grid: P = nx·ny; profile: P = nx; polygons: P = sum of the table), byte length
/// exactly what the header implies, finite header numbers, non-negative scales,
/// polygon sides known. Any failure gives a ProtocolError (code bad_message, or
/// unsupported_protocol for another version). Never throws.
std::variant<DecodedFrame, ProtocolError> decode_frame(std::span<const std::uint8_t> bytes);

/// Same, decoding into @p out and reusing its buffers (no allocation once warm:
/// for a load generator). On error @p out holds a partial frame; do not use it.
std::optional<ProtocolError> decode_frame(std::span<const std::uint8_t> bytes, DecodedFrame& out);

/// Worst-case absolute error (metres) of a q16-encoded coordinate whose axis'
/// bounding box is [lo, hi], as decoded in double precision: half a quantization
/// step of the f32 scale actually sent, plus the rounding of the f32 offset
/// (encode_frame() rounds the offset down and the scale up so that the box is
/// covered, hence this bound holds for every point).
double q16_error_bound(double lo, double hi);

/// True when two encoded frames carry the same geometry (every byte equal except
/// the seq field): the server may skip sending an unchanged pose.
bool same_geometry(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b);

}  // namespace pageturn::protocol
