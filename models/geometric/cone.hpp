#pragma once
/// @file cone: the page wrapped on a cone (survey Section 3.2; Card et al. 2006,
/// Hong et al. 2006).

#include "models/core/model.hpp"

namespace pageturn::geometric {

/// The page wrapped on a cone that touches the book along the spine, with its
/// apex A = (0, −a, 0) on the spine's line at or below the page's foot (a ≥ 0) and
/// half-angle θ (Hong et al.'s parameters). Unrolling a cone is an isometry: a
/// material point at distance R = |q − A| from the apex and at angle φ from the
/// spine direction goes to slant distance R at circumferential angle β = φ/sin θ:
///   x' = r sin β,  y' = −a + R − r sin θ (1 − cos β),  z' = r cos θ (1 − cos β),
///   r = R sin θ.
/// The shape is parameterised by b = φ_C ∈ [0, π/2], the corner's angle seen from
/// the apex (a = W / tan b: b = 0 puts the apex at infinity, the cylinder of
/// Section 3.1; b = π/2 puts it at the spine's foot), and u = β_C/2 ∈ [b/2, π/2],
/// half the corner's wrap (sin θ = b/2u ≤ 1; at most half a turn).
///
/// Both x and y of the pointer set the pose: (b, u) are solved so that the
/// corner lies over the pointer (x' = |x|, y' = y) -- the cone fixes the corner's
/// height itself, as the cylinder does. A cone touching the spine cannot carry the
/// corner everywhere (dragging it far up the page at the outer edge needs a fold,
/// which no smooth wrap gives: the survey notes this model "is hardly curled at
/// all"); there the pose with the corner nearest the pointer is taken, and the
/// target reports where the corner went. Past the spine (x < 0) the pose is the
/// one for |x| turned about the spine by π − 2α, α the corner's elevation angle,
/// which is the cylinder's second half and ends flat and mirrored.
class Cone final : public PageModel {
 public:
  explicit Cone(const ModelOptions& options) : PageModel(options) {}
  std::string_view name() const override { return "cone"; }
  PoseKind kind() const override { return PoseKind::grid; }

  /// The cone for a planar corner position (bottom-corner frame).
  struct Shape {
    double b = 0;         ///< corner angle from the apex, φ_C
    double u = 0;         ///< half the corner's wrap angle, β_C / 2
    double rotation = 0;  ///< turn about the spine (second half)
  };
  Shape shape_for(Vec2 planar) const;

 protected:
  void pose_bottom(const Target& target, Pose& out) override;
};

/// The fit's closed-form corner, exposed for its tests.
namespace cone_detail {
/// The corner (x, y) of the cone at (b, t) (t ∈ [0, 1] from flat to the largest
/// wrap) and its partial derivatives, in closed form (cone.cpp).
struct CornerJacobian {
  Vec2 p, d_b, d_t;
};
CornerJacobian corner_and_jacobian(double w, double b, double t);
/// The same corner through the general map of every vertex (for comparison).
Vec2 corner_by_wrap(double w, double b, double t);
}  // namespace cone_detail

}  // namespace pageturn::geometric
