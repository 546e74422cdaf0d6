#include "models/cone.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pageturn {

namespace {

/// A material point (x, y) on the cone (apex depth a = −A_y ≥ 0, sin θ = s,
/// cos θ = c), before the rotation about the spine. Stable for a huge apex depth:
/// A_y + R is written as (x² + y² + 2ya)/(R + a) and 1 − cos β as 2 sin²(β/2).
inline Vec3 wrap(double x, double y, double a, double s, double c) {
  const double dy = y + a;
  const double rr = std::sqrt(x * x + dy * dy);
  if (rr == 0.0) return {0.0, y, 0.0};
  const double beta = std::atan2(x, dy) / s;
  const double sh = std::sin(0.5 * beta), ch = std::cos(0.5 * beta);
  const double r = rr * s;
  const double vers = 2.0 * sh * sh;  // 1 − cos β
  return {2.0 * r * sh * ch, (x * x + y * y + 2.0 * y * a) / (rr + a) - r * s * vers,
          r * c * vers};
}

}  // namespace

Cone::Shape Cone::shape_for(const Vec3& t_in) const {
  const double w = sheet().width;
  Vec3 t = t_in;
  t.y = std::max(t.y, 1e-6 * w);
  Shape sh;
  const double t2 = dot(t, t);
  const double a = std::max(0.0, (w * w - t2) / (2.0 * t.y));  // a = −A_y
  sh.apex_y = -a;
  const double rc = std::hypot(w, a);
  const double phi_c = std::atan2(w, a);
  // Corner height on the cone: R_C sin²θ (1 − cos β_C) = A_y + R_C − T_y =: c R_C,
  // with β_C = φ_C / sin θ this is (φ_C²/2) sinc²(u) = c, u = φ_C / (2 sin θ).
  const double c = std::max(0.0, (w * w / (rc + a) - t.y) / rc);
  const double kappa = std::clamp(std::sqrt(2.0 * c) / phi_c, 2.0 / std::numbers::pi, 1.0);
  // u ∈ [φ_C/2, π/2]: sin θ ≤ 1, and the corner curls at most half a turn.
  const double u = std::clamp(wrap_angle(1.0, kappa), 0.5 * phi_c, 0.5 * std::numbers::pi);
  sh.sin_theta = std::min(1.0, phi_c / (2.0 * u));
  const double cos_theta = std::sqrt(std::max(0.0, 1.0 - sh.sin_theta * sh.sin_theta));
  const Vec3 corner = wrap(w, 0.0, a, sh.sin_theta, cos_theta);
  // Turn about the spine so that the corner's (x, z) direction is the target's;
  // never downwards, which would push the page into the book.
  const double want = std::atan2(t.z, t.x);
  const double have = std::atan2(corner.z, corner.x);
  sh.rotation = std::clamp(want - have, 0.0, std::numbers::pi);
  return sh;
}

void Cone::pose_bottom(const Target& target, Pose& out) {
  const Sheet& s = sheet();
  const Grid& gr = grid();
  out.kind = PoseKind::grid;
  out.polygons.clear();
  out.vertices.resize(static_cast<std::size_t>(gr.vertex_count()));

  const Shape shape = shape_for(target.position);
  const double a = -shape.apex_y, sn = shape.sin_theta;
  const double cs = std::sqrt(std::max(0.0, 1.0 - sn * sn));
  const double cr = std::cos(shape.rotation), sr = std::sin(shape.rotation);
  const double dx = s.width / (gr.nx - 1), dy = s.height / (gr.ny - 1);
  Vec3* v = out.vertices.data();
  for (int j = 0; j < gr.ny; ++j) {
    const double y = dy * j;
    for (int i = 0; i < gr.nx; ++i, ++v) {
      const Vec3 p = wrap(dx * i, y, a, sn, cs);
      *v = {p.x * cr - p.z * sr, p.y, p.x * sr + p.z * cr};
    }
  }
  // Where the corner actually went (equal to the target unless clamped).
  out.target.position = out.vertices[static_cast<std::size_t>(gr.nx - 1)];
  out.target.planar = {out.target.position.x, out.target.position.y};
}

}  // namespace pageturn
