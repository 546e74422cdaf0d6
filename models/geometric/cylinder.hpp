#pragma once
/// @file cylinder: the page wrapped on a cylinder (survey Section 3.1).

#include "models/core/model.hpp"

namespace pageturn::geometric {

/// The page wrapped around a cylinder parallel to the spine. Only the pointer's x
/// controls the pose (Section 3.1), through the arc angle β ∈ [0, π] of the bent
/// page, with the corner's chord projecting to |x| (sin β / β = |x|/W; its height
/// is then corner_height(), the shared heuristic). The radius r = W/β is infinite
/// at rest, shrinks to W/π at the midpoint (the page a half-cylinder standing on
/// the spine) and grows again: flat at both ends.
///
/// A material point at arc length s from the spine, φ = s/r:
///   first half (x ≥ 0): the cylinder touches the book at the spine (angle NCS = 0)
///     X = r sin φ,                 Z = r(1 − cos φ)
///   second half (x < 0): the same arc turned about the spine by π − β, so the
///     axis moves down and to the left (angle NCS = 180° − β) and the free edge
///     stays level on top of the circle:
///     X = r(sin(β − φ) − sin β),   Z = r(cos(β − φ) − cos β)
/// Both agree at β = π. Arc length is preserved exactly (isometric); the profile
/// costs O(nx) and every row repeats it (rows_identical).
class Cylinder final : public PageModel {
 public:
  explicit Cylinder(const ModelOptions& options) : PageModel(options) {}
  std::string_view name() const override { return "cylinder"; }
  PoseKind kind() const override { return PoseKind::grid; }

 protected:
  void pose_bottom(const Target& target, Pose& out) override;
};

}  // namespace pageturn::geometric
