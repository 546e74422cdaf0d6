#pragma once
/// @file The crease of the peeling models (survey Section 2, Fig. 2).

#include "models/core/pose.hpp"
#include "models/core/sheet.hpp"
#include "models/core/vec.hpp"

namespace pageturn::geometric {

/// The fold of the corner C = (W, 0) onto P, in the bottom-corner frame: the crease
/// is the perpendicular bisector of CP (Fig. 2(c), 2(d)).
struct CreaseFrame {
  Vec2 mid;        ///< M = (C + P)/2, on the crease
  Vec2 normal;     ///< n = (C − P)/|C − P|: towards the folded side
  Vec2 direction;  ///< t = n rotated by +90°: along the crease
  double length;   ///< |C − P|; 0 at rest
  /// Signed distance of q from the crease, positive on the folded side (C's).
  double side(Vec2 q) const { return dot(q - mid, normal); }
};

/// The crease frame for the constrained corner position @p p.
/// length is 0 (and the frame unusable) when p is on the corner.
CreaseFrame crease_frame(const Sheet& sheet, Vec2 p);

/// The segment of the line through @p point along @p direction that lies on the
/// page rectangle; present = false when the line misses it. `from` is the end
/// with the smaller y (ties: smaller x).
Crease clip_to_page(const Sheet& sheet, Vec2 point, Vec2 direction);

}  // namespace pageturn::geometric
