#pragma once
/// @file cone: the page wrapped on a cone (survey Section 3.2; Card et al. 2006,
/// Hong et al. 2006).

#include "models/model.hpp"

namespace pageturn {

/// The page wrapped on a cone that touches the book along the spine, with its
/// apex A = (0, A_y, 0) on the spine's line below the page (A_y ≤ 0) and
/// half-angle θ, then turned about the spine by ρ (Hong et al.'s parameters).
/// Unrolling a cone is an isometry: a material point at distance R = |q − A| from
/// the apex and angle φ from the spine direction goes to slant distance R at
/// circumferential angle β = φ / sin θ:
///   x' = r sin β,  y' = A_y + R − r sin θ (1 − cos β),  z' = r cos θ (1 − cos β),
///   r = R sin θ,
/// then (x', z') is rotated by ρ about the Y axis. Both x and y of the pointer
/// set the pose: the wrapping fixes the apex, so the corner keeps its distance
/// from it, |T − A| = |C − A|, which gives the apex in closed form,
///   A_y = (|T|² − W²) / (2 T_y);
/// the corner's height on the cone then fixes θ (one monotone equation in sin θ,
/// solved as an inverse sinc), and ρ turns the corner onto T. A pointer on or
/// below the bottom edge (T_y → 0) sends the apex to infinity: the cone becomes
/// the cylinder of Section 3.1, continuously (T_y is kept ≥ 1e-6·W). Where the
/// corner cannot reach T without curling past a half turn or dipping below the
/// book, θ and ρ are clamped and the target reports where the corner went.
class Cone final : public PageModel {
 public:
  explicit Cone(const ModelOptions& options) : PageModel(options) {}
  std::string_view name() const override { return "cone"; }
  PoseKind kind() const override { return PoseKind::grid; }

  /// The cone for a target (bottom-corner frame): apex height, sin θ, rotation ρ.
  struct Shape {
    double apex_y = 0;
    double sin_theta = 1;
    double rotation = 0;
  };
  Shape shape_for(const Vec3& target) const;

 protected:
  void pose_bottom(const Target& target, Pose& out) override;
};

}  // namespace pageturn
