#pragma once
/// @file peel2d: the flat dog-ear of the survey's Section 2 (Beaudouin-Lafon 2001).

#include "models/core/model.hpp"

namespace pageturn::geometric {

/// The page creased flat along the perpendicular bisector of CP. Output is three
/// exact polygons, no grid, constant time: the unturned part (front), the flap
/// reflected across the crease (back: the triangle PRS of Fig. 2(a) or the
/// quadrilateral PQRS of Fig. 2(b)) and the region of the page beneath it
/// uncovered (beneath: RCS or RBCS), which is the flap's mirror image. Texture
/// coordinates are the sheet's own (u = x/W, v = y/H of the material point; the
/// viewer shows the verso image on back polygons as (1 − u, v)). Degenerate
/// polygons (at rest: no flap; at the end: no front) are left out.
class Peel2d final : public PageModel {
 public:
  explicit Peel2d(const ModelOptions& options) : PageModel(options) {}
  std::string_view name() const override { return "peel2d"; }
  PoseKind kind() const override { return PoseKind::polygons; }

 protected:
  void pose_bottom(const Target& target, Pose& out) override;
  Target make_target(const Pointer& pointer) const override;
};

}  // namespace pageturn::geometric
