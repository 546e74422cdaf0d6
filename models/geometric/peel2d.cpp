#include "models/geometric/peel2d.hpp"

#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "models/geometric/crease.hpp"

namespace pageturn::geometric {

namespace {

/// A convex polygon of at most 6 points on the stack (a rectangle clipped by one
/// line has at most 5).
struct Poly {
  std::array<Vec2, 6> p;
  int n = 0;
  void add(Vec2 q) { p[static_cast<std::size_t>(n++)] = q; }
};

/// v.size() == n, compared in bytes: without the division by the element size.
template <class T>
inline bool has_size(const std::vector<T>& v, std::size_t n) {
  const auto bytes = reinterpret_cast<const char*>(std::to_address(v.end())) -
                     reinterpret_cast<const char*>(v.data());
  return static_cast<std::size_t>(bytes) == n * sizeof(T);
}

/// @p v resized to @p n elements unless it has them already (no allocation once
/// warm: a vector's capacity never shrinks).
template <class T>
inline void fit(std::vector<T>& v, std::size_t n) {
  if (!has_size(v, n)) v.resize(n);
}

/// Output slot @p k of @p out set to @p side with @p n points.
inline Polygon& slot(Pose& out, std::size_t k, Side side, std::size_t n) {
  Polygon& dst = out.polygons[k];
  dst.side = side;
  if (!has_size(dst.points, n)) {
    dst.points.resize(n);
    dst.uv.resize(n);
  }
  return dst;
}

/// The crease frame of crease_frame(), computed here so that it inlines (the same
/// arithmetic, the same bits).
inline CreaseFrame frame_for(double w, Vec2 p) {
  const Vec2 c{w, 0.0};
  CreaseFrame f;
  const Vec2 d = c - p;
  f.length = norm(d);
  f.mid = 0.5 * (c + p);
  f.normal = f.length > 0 ? (1.0 / f.length) * d : Vec2{1.0, 0.0};
  f.direction = {-f.normal.y, f.normal.x};
  return f;
}

/// The crease's ends in the order of Crease: the smaller y first (ties: smaller x).
inline void set_crease(Crease& c, Vec2 a, Vec2 b) {
  c.present = true;
  const bool swap = b.y < a.y || (b.y == a.y && b.x < a.x);
  c.from = swap ? b : a;
  c.to = swap ? a : b;
}

/// At rest: the whole page, front side up, no crease.
[[gnu::noinline, gnu::cold]] void pose_rest(double w, double h, Pose& out) {
  const double u1 = w * (1.0 / w), v1 = h * (1.0 / h);
  fit(out.polygons, 1);
  Polygon& front = slot(out, 0, Side::front, 4);
  front.points[0] = {0, 0, 0};
  front.points[1] = {w, 0, 0};
  front.points[2] = {w, h, 0};
  front.points[3] = {0, h, 0};
  front.uv[0] = {0, 0};
  front.uv[1] = {u1, 0};
  front.uv[2] = {u1, v1};
  front.uv[3] = {0, v1};
}

/// The general case (the crease through a corner, or a pointer a rounding error
/// outside the lens): one Sutherland–Hodgman pass splits the page along the
/// crease: side ≤ 0 stays (front), side ≥ 0 is turned over; the cut points are
/// the crease's ends. @p p is the corner's target (not at rest).
[[gnu::noinline, gnu::cold]] void pose_general(double w, double h, Vec2 p, Pose& out) {
  const CreaseFrame f = frame_for(w, p);
  const std::array<Vec2, 4> page{{{0, 0}, {w, 0}, {w, h}, {0, h}}};  // D C B A
  std::array<double, 4> sd;
  for (std::size_t k = 0; k < 4; ++k) sd[k] = f.side(page[k]);
  Poly kept, folded;
  Vec2 cut[2];
  int cuts = 0;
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
  if (cuts == 2) set_crease(out.crease, cut[0], cut[1]);

  // A polygon is degenerate (left out) when the crease only touches it: at the
  // end of the turn nothing stays.
  const double eps = 1e-12 * (w + h);
  const bool front = kept.n >= 3 && std::min({sd[0], sd[1], sd[2], sd[3]}) < -eps;
  const bool flap = folded.n >= 3 && sd[1] > eps;
  const std::size_t count = static_cast<std::size_t>(front) + (flap ? 2 : 0);
  fit(out.polygons, count);
  const double iw = 1.0 / w, ih = 1.0 / h;
  std::size_t next = 0;
  auto emit = [&](Side side, const Poly& poly, bool reflect) {
    const auto n = static_cast<std::size_t>(poly.n);
    Polygon& dst = slot(out, next++, side, n);
    for (std::size_t k = 0; k < n; ++k) {
      // Reflection across the crease reverses the winding: walk backwards so
      // that every polygon stays counter-clockwise seen from +z.
      const Vec2 q = reflect ? poly.p[n - 1 - k] : poly.p[k];
      const Vec2 m = reflect ? q - (2.0 * f.side(q)) * f.normal : q;
      dst.points[k] = {m.x, m.y, 0.0};
      dst.uv[k] = {q.x * iw, q.y * ih};
    }
  };
  if (front) emit(Side::front, kept, false);
  if (flap) {
    emit(Side::back, folded, true);
    emit(Side::beneath, folded, false);
  }
}

}  // namespace

Target Peel2d::make_target(const Pointer& pointer) const {
  return planar_target_for(sheet(), pointer);
}

void Peel2d::pose_bottom(const Target& target, Pose& out) {
  const double w = sheet().width, h = sheet().height;
  out.kind = PoseKind::polygons;
  out.vertices.clear();

  // The frame of crease_frame(), with its arithmetic: M = (C + P)/2, n = (C − P)/|C − P|.
  const Vec2 c{w, 0.0}, d = c - target.planar;
  const double length = norm(d);
  // A fold shorter than this (a nanometre on a book page) is no fold.
  if (length <= 1e-9 * w) return pose_rest(w, h, out);
  CreaseFrame f;
  f.length = length;
  f.mid = 0.5 * (c + target.planar);
  f.normal = (1.0 / length) * d;

  // Signed distances of the corners D C B A from the crease (> 0: folded). A
  // polygon is left out when the crease only touches it.
  const double s0 = f.side({0, 0}), s1 = f.side({w, 0}), s2 = f.side({w, h}), s3 = f.side({0, h});
  if (!(s0 < 0 && s1 > 0 && s3 < 0 && s2 != 0)) return pose_general(w, h, target.planar, out);
  const double eps = 1e-12 * (w + h);
  const bool has_front = std::min({s0, s2, s3}) < -eps;  // s1 > 0
  const bool has_flap = s1 > eps;

  // The cases of Fig. 2 (every pose the tearing constraint allows but the limits
  // where the crease runs through a corner): the crease enters through the
  // bottom edge DC at Q and leaves through the right edge CB at R (B kept: the
  // flap is the triangle Q C R) or through the top edge BA (B folded: the
  // quadrilateral Q C B R). These are the polygons pose_general gives, in its
  // order and with its arithmetic, written out.
  const bool triangle = s2 < 0;
  const std::size_t count = static_cast<std::size_t>(has_front) + (has_flap ? 2 : 0);
  fit(out.polygons, count);
  const double iw = 1.0 / w, ih = 1.0 / h;
  const double u1 = w * iw, v1 = h * ih;
  const Vec2 q{(s0 / (s0 - s1)) * w, 0.0};
  // R = (w, t h) on CB or (w − t w, h) on BA.
  const Vec2 r = triangle ? Vec2{w, (s1 / (s1 - s2)) * h} : Vec2{w - (s2 / (s2 - s3)) * w, h};
  const Vec2 ruv{r.x * iw, r.y * ih};
  const double qu = q.x * iw;
  set_crease(out.crease, q, r);
  std::size_t k = 0;
  if (has_front) {
    Polygon& front = slot(out, k++, Side::front, triangle ? 5 : 4);
    Vec3* p = front.points.data();
    Vec2* t = front.uv.data();
    p[0] = {0, 0, 0};
    t[0] = {0, 0};
    p[1] = {q.x, 0, 0};
    t[1] = {qu, 0};
    p[2] = {r.x, r.y, 0};
    t[2] = ruv;
    if (triangle) {
      p[3] = {w, h, 0};
      t[3] = {u1, v1};
      p[4] = {0, h, 0};
      t[4] = {0, v1};
    } else {
      p[3] = {0, h, 0};
      t[3] = {0, v1};
    }
  }
  if (!has_flap) return;
  // The flap reflected across the crease, walked backwards so that it stays
  // counter-clockwise; beneath it the same region of the next page.
  const std::size_t n = triangle ? 3 : 4;
  Polygon& back = slot(out, k++, Side::back, n);
  Polygon& below = slot(out, k, Side::beneath, n);
  auto reflect = [&f](Vec2 a, double side) -> Vec3 {
    const double s2x = 2.0 * side;
    return {a.x - s2x * f.normal.x, a.y - s2x * f.normal.y, 0.0};
  };
  Vec3* bp = back.points.data();
  Vec2* bt = back.uv.data();
  Vec3* p = below.points.data();
  Vec2* t = below.uv.data();
  p[0] = {q.x, 0, 0};
  t[0] = {qu, 0};
  p[1] = {w, 0, 0};
  t[1] = {u1, 0};
  bp[n - 1] = reflect(q, f.side(q));
  bt[n - 1] = {qu, 0};
  bp[n - 2] = reflect({w, 0}, s1);
  bt[n - 2] = {u1, 0};
  if (!triangle) {
    p[2] = {w, h, 0};
    t[2] = {u1, v1};
    bp[1] = reflect({w, h}, s2);
    bt[1] = {u1, v1};
  }
  p[n - 1] = {r.x, r.y, 0};
  t[n - 1] = ruv;
  bp[0] = reflect(r, f.side(r));
  bt[0] = ruv;
}

}  // namespace pageturn::geometric
