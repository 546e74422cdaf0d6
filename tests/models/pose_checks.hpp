#pragma once
// Checks on whole poses shared by the model tests: edge strain against the rest
// lengths, distance between poses, polygon area, lowest z.

#include <algorithm>
#include <cmath>
#include <vector>

#include "models/core/mesh.hpp"
#include "models/core/pose.hpp"

namespace pageturn::test {

/// Largest relative change of a grid edge's length (the i and j edges) against
/// its rest length: 0 for an exact isometry of the sampled sheet.
inline double max_edge_strain(const Sheet& s, const Grid& g, const std::vector<Vec3>& v) {
  const double dx = s.width / (g.nx - 1), dy = s.height / (g.ny - 1);
  double worst = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const Vec3 p = v[j * g.nx + i];
      if (i + 1 < g.nx) worst = std::max(worst, std::abs(norm(v[j * g.nx + i + 1] - p) / dx - 1));
      if (j + 1 < g.ny) worst = std::max(worst, std::abs(norm(v[(j + 1) * g.nx + i] - p) / dy - 1));
    }
  return worst;
}

/// Largest distance between corresponding vertices of two grid poses.
inline double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, norm(a[k] - b[k]));
  return worst;
}

/// Signed area of a planar polygon (x, y of its points), positive counter-clockwise.
inline double signed_area(const std::vector<Vec3>& p) {
  double a = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec3 u = p[k], w = p[(k + 1) % p.size()];
    a += u.x * w.y - u.y * w.x;
  }
  return 0.5 * a;
}

inline double min_z(const std::vector<Vec3>& v) {
  double z = INFINITY;
  for (const auto& p : v) z = std::min(z, p.z);
  return z;
}

}  // namespace pageturn::test
