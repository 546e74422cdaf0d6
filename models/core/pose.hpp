#pragma once
/// @file A pose: what a model hands out for one pointer position.

#include <vector>

#include "models/core/mesh.hpp"
#include "models/core/pointer.hpp"
#include "models/core/vec.hpp"

namespace pageturn {

/// Grid models give vertex positions; peel2d gives exact polygons.
enum class PoseKind : unsigned char { grid, polygons };

/// A planar polygon of peel2d with the page's texture coordinates at its corners.
/// side: front = the unturned part of the page (recto), back = the turned flap
/// showing the verso, beneath = the revealed part of the next page. Points are
/// counter-clockwise seen from +z.
struct Polygon {
  Side side = Side::front;
  std::vector<Vec3> points;
  std::vector<Vec2> uv;
};

/// The crease of peel2d/peel3d, where it crosses the page: the viewer draws the
/// shading on the bend and the shadow beneath along it (survey Section 2).
struct Crease {
  bool present = false;  ///< false at rest (pointer on the corner)
  Vec2 from;             ///< on the bottom edge or the spine side (book coordinates)
  Vec2 to;               ///< on the right or the top edge
};

struct Pose {
  PoseKind kind = PoseKind::grid;
  Grid grid;                      ///< grid models
  std::vector<Vec3> vertices;     ///< grid order, book coordinates
  std::vector<Polygon> polygons;  ///< peel2d
  Target target;                  ///< where the corner was driven to
  Crease crease;
  /// 0 flat at rest on the right, 1 flat on the left, from the corner's x:
  /// (W − x)/(2W) clamped to [0, 1].
  double progress = 0;
  int iterations = 1;  ///< solver iterations (1 for the geometric models)
  /// True when every row of the grid has the same x and z (the cylinder): a
  /// client may be sent one profile row (docs/architecture.md, "Skip what the
  /// scene does not need").
  bool rows_identical = false;
};

/// True when every number in the pose is finite.
bool finite(const Pose& pose);

}  // namespace pageturn
