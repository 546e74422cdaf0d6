#pragma once
/// @file The pointer, the corner it drags, and the target every model drives the
/// corner to: the survey's tearing constraint (Section 2, Fig. 3) and the height
/// heuristic (Section 3). One function, used by every model and by the cache.

#include <cstdint>

#include "models/core/sheet.hpp"
#include "models/core/vec.hpp"

namespace pageturn {

/// Which outer corner the reader holds: (W, 0) or (W, H).
enum class Corner : std::uint8_t { bottom, top };

/// Where the reader's pointer is, on the book's plane (book coordinates, metres).
struct Pointer {
  double x = 0;
  double y = 0;
  Corner corner = Corner::bottom;
};

/// The corner's constrained position. Models work in the bottom-corner frame (the
/// top corner is the same problem mirrored in y ↦ H − y); `planar` and `position`
/// are given in that frame, `book()` in book coordinates.
struct Target {
  Vec2 planar;          ///< the pointer after the tearing constraint (bottom-corner frame)
  Vec3 position;        ///< planar + the heuristic height (bottom-corner frame)
  bool mapped = false;  ///< true when the pointer was moved onto the arc
  Corner corner = Corner::bottom;

  /// position in book coordinates (mirrored back for the top corner).
  Vec3 book(const Sheet& sheet) const;
};

/// The survey's Fig. 3 constraint in the bottom-corner frame. The spine runs from
/// D = (0, 0) to A = (0, H); folding the corner C = (W, 0) to P keeps the spine in
/// place iff D and A stay on the fixed side of the crease (the perpendicular
/// bisector of CP), i.e. |P − D| ≤ |C − D| = W and |P − A| ≤ |C − A| = √(W² + H²).
/// A pointer outside that lens is mapped to its nearest point in it: onto the arc
/// of the first circle (the survey's "mapped position of the mouse"), onto the
/// second, or — where both bind — onto their intersections (W, 0) and (−W, 0).
/// @param mapped set to whether the point was moved.
/// @throws InvalidInput for a non-finite pointer.
Vec2 constrain_corner(const Sheet& sheet, Vec2 pointer, bool* mapped = nullptr);

/// The height heuristic (Section 3: "the z-value of P is assigned by a simple
/// heuristic"). The corner is lifted to the height it would have if the page's
/// bottom edge, of length W, were wrapped on a circular arc tangent to the book at
/// the spine whose chord projects to the planar distance ρ = |P − D|:
///   ρ = W sin β / β,   z = W (1 − cos β) / β,   β ∈ [0, π].
/// So z = 0 at rest (ρ = W) and at the end of the turn, z = 2W/π when the corner is
/// over the spine, and ρ² + z² = (chord)² ≤ W²: the target never tears the page. It
/// is exactly the corner height of the cylinder model, so that model and this
/// heuristic agree.
/// @param rho planar distance of the corner from the spine's foot, in [0, W].
double corner_height(double width, double rho);

/// Maps a pointer to its target: validates it, mirrors the top corner into the
/// bottom-corner frame, applies constrain_corner and corner_height.
/// @throws InvalidInput for a non-finite pointer.
Target target_for(const Sheet& sheet, const Pointer& pointer);

/// Same as target_for without the height (z = 0): for the flat peel2d model.
Target planar_target_for(const Sheet& sheet, const Pointer& pointer);

/// The arc angle β of corner_height for ρ (exposed for the cylinder model).
double wrap_angle(double width, double rho);

}  // namespace pageturn
