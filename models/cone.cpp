#include "models/cone.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pageturn {

namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;

/// The cone of (b, u) for a page of width w, ready to map points.
struct Wrap {
  bool flat = false;      // u = 0: no wrap
  bool cylinder = false;  // b = 0: apex at infinity
  double a = 0;           // apex depth below the page's foot
  double s = 1, c = 0;    // sin θ, cos θ
  double r_cyl = 0;       // cylinder radius, when cylinder

  Wrap(double w, double b, double u) {
    if (u < 1e-12) {
      flat = true;
      return;
    }
    if (b < 1e-9) {
      cylinder = true;
      r_cyl = w / (2.0 * u);
      return;
    }
    a = w / std::tan(b);
    s = std::min(1.0, b / (2.0 * u));
    c = std::sqrt(std::max(0.0, 1.0 - s * s));
  }

  /// Material point (x, y) on the cone, before any turn about the spine. Stable
  /// for a huge apex depth: −a + R is written as (x² + y² + 2ya)/(R + a) and
  /// 1 − cos β as 2 sin²(β/2).
  Vec3 operator()(double x, double y) const {
    if (flat) return {x, y, 0.0};
    if (cylinder) {
      const double h = 0.5 * x / r_cyl, sh = std::sin(h);
      return {2.0 * r_cyl * sh * std::cos(h), y, 2.0 * r_cyl * sh * sh};
    }
    const double dy = y + a;
    const double rr = std::sqrt(x * x + dy * dy);
    if (rr == 0.0) return {0.0, y, 0.0};
    const double half_beta = 0.5 * std::atan2(x, dy) / s;
    const double sh = std::sin(half_beta), ch = std::cos(half_beta);
    const double r = rr * s;
    const double vers = 2.0 * sh * sh;  // 1 − cos β
    return {2.0 * r * sh * ch, (x * x + y * y + 2.0 * y * a) / (rr + a) - r * s * vers,
            r * c * vers};
  }
};

Vec3 corner_of(double w, double b, double u) { return Wrap(w, b, u)(w, 0.0); }

/// Keeps (b, u) in the domain b ∈ [0, π/2], u ∈ [b/2, π/2].
void project(double& b, double& u) {
  b = std::clamp(b, 0.0, kHalfPi);
  u = std::clamp(u, 0.5 * b, kHalfPi);
}

}  // namespace

Cone::Shape Cone::shape_for(Vec2 planar) const {
  const double w = sheet().width;
  const Vec2 want{std::abs(planar.x), std::max(planar.y, 0.0)};
  Shape sh;
  // Start from the cylinder through the pointer's x (b = 0, sin 2u / 2u = |x|/W),
  // then Levenberg–Marquardt on |corner_xy(b, u) − want|² within the domain.
  double b = 0.0, u = 0.5 * wrap_angle(w, want.x);
  project(b, u);
  auto residual = [&](double bb, double uu) {
    const Vec3 c = corner_of(w, bb, uu);
    return Vec2{c.x - want.x, c.y - want.y};
  };
  Vec2 r = residual(b, u);
  double cost = dot(r, r), lambda = 1e-6;
  const double tol = 1e-24 * w * w;  // corner within ~1e-12 W
  for (int it = 0; it < 60 && cost > tol; ++it) {
    // Jacobian by central differences (a few ns each; the map is smooth).
    const double h = 1e-7;
    double bp = b + h, bm = b - h, up = u + h, um = u - h;
    bm = std::max(bm, 0.0);
    const Vec2 rb = (1.0 / (bp - bm)) * (residual(bp, u) - residual(bm, u));
    up = std::min(up, kHalfPi);
    const Vec2 ru = (1.0 / (up - um)) * (residual(b, up) - residual(b, um));
    // Normal equations of the 2×2 problem with damping λ.
    const double jbb = dot(rb, rb), jbu = dot(rb, ru), juu = dot(ru, ru);
    const double gb = dot(rb, r), gu = dot(ru, r);
    bool improved = false;
    for (int k = 0; k < 12 && !improved; ++k) {
      const double a11 = jbb * (1 + lambda) + 1e-18, a22 = juu * (1 + lambda) + 1e-18;
      const double det = a11 * a22 - jbu * jbu;
      if (!(det > 0)) {
        lambda *= 10;
        continue;
      }
      double nb = b - (a22 * gb - jbu * gu) / det;
      double nu = u - (a11 * gu - jbu * gb) / det;
      project(nb, nu);
      const Vec2 nr = residual(nb, nu);
      const double ncost = dot(nr, nr);
      if (ncost < cost) {
        b = nb;
        u = nu;
        r = nr;
        cost = ncost;
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;  // at the nearest reachable corner
  }
  sh.b = b;
  sh.u = u;
  if (planar.x < 0) {
    const Vec3 c = corner_of(w, b, u);
    sh.rotation = std::numbers::pi - 2.0 * std::atan2(c.z, c.x);
  }
  return sh;
}

void Cone::pose_bottom(const Target& target, Pose& out) {
  const Sheet& s = sheet();
  const Grid& gr = grid();
  out.kind = PoseKind::grid;
  out.polygons.clear();
  out.vertices.resize(static_cast<std::size_t>(gr.vertex_count()));

  const Shape shape = shape_for(target.planar);
  const Wrap wrap(s.width, shape.b, shape.u);
  const double cr = std::cos(shape.rotation), sr = std::sin(shape.rotation);
  const double dx = s.width / (gr.nx - 1), dy = s.height / (gr.ny - 1);
  Vec3* v = out.vertices.data();
  for (int j = 0; j < gr.ny; ++j) {
    const double y = dy * j;
    v->x = 0.0;  // the spine column stays on the Y axis, exactly
    v->y = y;
    v->z = 0.0;
    ++v;
    for (int i = 1; i < gr.nx; ++i, ++v) {
      const Vec3 p = wrap(dx * i, y);
      *v = {p.x * cr - p.z * sr, p.y, p.x * sr + p.z * cr};
    }
  }
  // Where the corner went: on the pointer where the cone can reach it.
  const Vec3 corner = out.vertices[static_cast<std::size_t>(gr.nx - 1)];
  out.target.position = corner;
  out.target.planar = {corner.x, corner.y};
}

}  // namespace pageturn
