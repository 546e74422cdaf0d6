#include "models/peel2d.hpp"

#include <array>

#include "models/crease.hpp"

namespace pageturn {

namespace {

/// One Sutherland–Hodgman pass: the part of the convex polygon @p in with
/// sign·side(q) ≤ 0 goes to @p out (as (point, uv) with uv = point / size).
void clip_half(const std::array<Vec2, 4>& in, const CreaseFrame& f, double sign,
               std::vector<Vec2>& out) {
  out.clear();
  for (std::size_t k = 0; k < in.size(); ++k) {
    const Vec2 a = in[k], b = in[(k + 1) % in.size()];
    const double sa = sign * f.side(a), sb = sign * f.side(b);
    if (sa <= 0) out.push_back(a);
    if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0)) {
      const double t = sa / (sa - sb);
      out.push_back(a + t * (b - a));
    }
  }
}

double signed_area(const std::vector<Vec2>& p) {
  double a = 0;
  for (std::size_t k = 0; k < p.size(); ++k) a += cross(p[k], p[(k + 1) % p.size()]);
  return 0.5 * a;
}

}  // namespace

Target Peel2d::make_target(const Pointer& pointer) const {
  return planar_target_for(sheet(), pointer);
}

void Peel2d::pose_bottom(const Target& target, Pose& out) {
  const double w = sheet().width, h = sheet().height;
  out.kind = PoseKind::polygons;
  out.vertices.clear();
  // Reuse the three polygons' buffers from pose to pose.
  out.polygons.resize(3);
  auto& front = out.polygons[0];
  auto& back = out.polygons[1];
  auto& beneath = out.polygons[2];
  front.side = Side::front;
  back.side = Side::back;
  beneath.side = Side::beneath;

  const std::array<Vec2, 4> page{{{0, 0}, {w, 0}, {w, h}, {0, h}}};  // D C B A
  const CreaseFrame f = crease_frame(sheet(), target.planar);
  // A fold shorter than this (a nanometre on a book page) is no fold.
  const bool at_rest = f.length <= 1e-9 * w;

  thread_local std::vector<Vec2> kept, folded;
  if (at_rest) {
    kept.assign(page.begin(), page.end());
    folded.clear();
  } else {
    clip_half(page, f, +1.0, kept);    // side ≤ 0: stays
    clip_half(page, f, -1.0, folded);  // side ≥ 0: turned over
    out.crease = clip_to_page(sheet(), f.mid, f.direction);
  }

  auto emit = [&](Polygon& poly, const std::vector<Vec2>& pts, bool reflect) {
    poly.points.clear();
    poly.uv.clear();
    if (pts.size() < 3 || std::abs(signed_area(pts)) <= 1e-12 * w * h) return;
    // Reflection across the crease reverses the winding: walk backwards so
    // that every polygon stays counter-clockwise seen from +z.
    const std::size_t n = pts.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 q = reflect ? pts[n - 1 - k] : pts[k];
      const Vec2 p = reflect ? q - (2.0 * f.side(q)) * f.normal : q;
      poly.points.push_back({p.x, p.y, 0.0});
      poly.uv.push_back({q.x / w, q.y / h});
    }
  };
  emit(front, kept, false);
  emit(back, folded, true);
  emit(beneath, folded, false);
  // Drop the empty ones, keeping the order front, back, beneath.
  std::size_t keep = 0;
  for (std::size_t k = 0; k < out.polygons.size(); ++k) {
    if (!out.polygons[k].points.empty()) {
      if (keep != k) std::swap(out.polygons[keep], out.polygons[k]);
      ++keep;
    }
  }
  out.polygons.resize(keep);
}

}  // namespace pageturn
