#include "models/geometric/crease.hpp"

#include <algorithm>
#include <limits>

namespace pageturn::geometric {

CreaseFrame crease_frame(const Sheet& sheet, Vec2 p) {
  const Vec2 c{sheet.width, 0.0};
  CreaseFrame f;
  const Vec2 d = c - p;
  f.length = norm(d);
  f.mid = 0.5 * (c + p);
  if (f.length > 0) {
    f.normal = (1.0 / f.length) * d;
  } else {
    f.normal = {1.0, 0.0};
  }
  f.direction = {-f.normal.y, f.normal.x};
  return f;
}

Crease clip_to_page(const Sheet& sheet, Vec2 point, Vec2 dir) {
  // Liang–Barsky: clip the infinite line point + λ·dir to [0, W] × [0, H].
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  auto slab = [&](double p0, double d, double min, double max) {
    if (d == 0.0) return p0 >= min && p0 <= max;
    double a = (min - p0) / d, b = (max - p0) / d;
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
    return lo <= hi;
  };
  Crease c;
  if (!slab(point.x, dir.x, 0.0, sheet.width) || !slab(point.y, dir.y, 0.0, sheet.height)) return c;
  Vec2 a = point + lo * dir, b = point + hi * dir;
  if (b.y < a.y || (b.y == a.y && b.x < a.x)) std::swap(a, b);
  c.present = true;
  c.from = a;
  c.to = b;
  return c;
}

}  // namespace pageturn::geometric
