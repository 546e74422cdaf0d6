#include "models/peel2d.hpp"

#include <algorithm>
#include <array>

#include "models/crease.hpp"

namespace pageturn {

namespace {

/// A convex polygon of at most 6 points on the stack (a rectangle clipped by one
/// line has at most 5).
struct Poly {
  std::array<Vec2, 6> p;
  int n = 0;
  void add(Vec2 q) { p[static_cast<std::size_t>(n++)] = q; }
};

}  // namespace

Target Peel2d::make_target(const Pointer& pointer) const {
  return planar_target_for(sheet(), pointer);
}

void Peel2d::pose_bottom(const Target& target, Pose& out) {
  const double w = sheet().width, h = sheet().height;
  out.kind = PoseKind::polygons;
  out.vertices.clear();

  const std::array<Vec2, 4> page{{{0, 0}, {w, 0}, {w, h}, {0, h}}};  // D C B A
  const CreaseFrame f = crease_frame(sheet(), target.planar);
  // A fold shorter than this (a nanometre on a book page) is no fold.
  const bool at_rest = f.length <= 1e-9 * w;

  // One Sutherland–Hodgman pass splits the page along the crease: side ≤ 0 stays
  // (front), side ≥ 0 is turned over; the cut points are the crease's ends.
  Poly kept, folded;
  Vec2 cut[2];
  int cuts = 0;
  std::array<double, 4> sd{};
  if (at_rest) {
    for (const Vec2 q : page) kept.add(q);
  } else {
    for (std::size_t k = 0; k < 4; ++k) sd[k] = f.side(page[k]);
    for (std::size_t k = 0; k < 4; ++k) {
      const std::size_t k1 = (k + 1) & 3;
      const Vec2 a = page[k], b = page[k1];
      const double sa = sd[k], sb = sd[k1];
      if (sa <= 0) kept.add(a);
      if (sa >= 0) folded.add(a);
      if (sa == 0 && cuts < 2) cut[cuts++] = a;
      if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0)) {
        const Vec2 q = a + (sa / (sa - sb)) * (b - a);
        kept.add(q);
        folded.add(q);
        if (cuts < 2) cut[cuts++] = q;
      }
    }
    if (cuts == 2) {
      out.crease.present = true;
      const bool swap = cut[1].y < cut[0].y || (cut[1].y == cut[0].y && cut[1].x < cut[0].x);
      out.crease.from = swap ? cut[1] : cut[0];
      out.crease.to = swap ? cut[0] : cut[1];
    }
  }

  // A polygon is degenerate (left out) when the crease only touches it: at rest
  // nothing is folded, at the end of the turn nothing stays.
  const double eps = 1e-12 * (w + h);
  const bool has_front = kept.n >= 3 && (at_rest || std::min({sd[0], sd[1], sd[2], sd[3]}) < -eps);
  const bool has_flap = !at_rest && folded.n >= 3 && sd[1] > eps;
  const std::size_t count = static_cast<std::size_t>(has_front) + (has_flap ? 2 : 0);
  if (out.polygons.size() != count) out.polygons.resize(count);
  const double iw = 1.0 / w, ih = 1.0 / h;
  std::size_t slot = 0;
  auto emit = [&](Side side, const Poly& poly, bool reflect) {
    Polygon& dst = out.polygons[slot++];
    dst.side = side;
    const auto n = static_cast<std::size_t>(poly.n);
    if (dst.points.size() != n) {
      dst.points.resize(n);
      dst.uv.resize(n);
    }
    for (std::size_t k = 0; k < n; ++k) {
      // Reflection across the crease reverses the winding: walk backwards so
      // that every polygon stays counter-clockwise seen from +z.
      const Vec2 q = reflect ? poly.p[n - 1 - k] : poly.p[k];
      const Vec2 p = reflect ? q - (2.0 * f.side(q)) * f.normal : q;
      dst.points[k] = {p.x, p.y, 0.0};
      dst.uv[k] = {q.x * iw, q.y * ih};
    }
  };
  if (has_front) emit(Side::front, kept, false);
  if (has_flap) {
    emit(Side::back, folded, true);
    emit(Side::beneath, folded, false);
  }
}

}  // namespace pageturn
