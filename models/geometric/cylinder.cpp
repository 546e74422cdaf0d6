#include "models/geometric/cylinder.hpp"

#include <cmath>

namespace pageturn::geometric {

void Cylinder::pose_bottom(const Target& target, Pose& out) {
  const Sheet& s = sheet();
  const Grid& gr = grid();
  out.kind = PoseKind::grid;
  out.polygons.clear();
  out.rows_identical = true;
  out.vertices.resize(static_cast<std::size_t>(gr.vertex_count()));

  const double w = s.width;
  const double x = target.planar.x;  // |x| ≤ W by the tearing constraint
  const bool second_half = x < 0;
  const double beta = wrap_angle(w, std::abs(x));
  const double ds = w / (gr.nx - 1);

  // The profile, written into row 0 (stable forms: 1 − cos as 2 sin², and the
  // differences of the second half as products, so a huge radius loses nothing).
  Vec3* row = out.vertices.data();
  if (beta < 1e-12) {
    for (int i = 0; i < gr.nx; ++i) row[i] = {second_half ? -ds * i : ds * i, 0.0, 0.0};
  } else {
    const double r = w / beta;
    for (int i = 0; i < gr.nx; ++i) {
      const double phi = ds * i / r;
      const double sh = std::sin(0.5 * phi);
      if (!second_half) {
        row[i] = {r * std::sin(phi), 0.0, 2.0 * r * sh * sh};
      } else {
        const double m = beta - 0.5 * phi;
        row[i] = {-2.0 * r * std::cos(m) * sh, 0.0, 2.0 * r * std::sin(m) * sh};
      }
    }
  }
  row[0] = {0.0, 0.0, 0.0};  // the spine column stays on the Y axis, exactly
  const double dy = s.height / (gr.ny - 1);
  for (int j = 1; j < gr.ny; ++j) {
    Vec3* dst = row + static_cast<std::ptrdiff_t>(j) * gr.nx;
    const double y = dy * j;
    for (int i = 0; i < gr.nx; ++i) dst[i] = {row[i].x, y, row[i].z};
  }
  // The cylinder honours only x: report where the corner actually is.
  const Vec3 corner = row[gr.nx - 1];
  out.target.position = corner;
  out.target.planar = {corner.x, 0.0};
}

}  // namespace pageturn::geometric
