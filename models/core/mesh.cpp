#include "models/core/mesh.hpp"

namespace pageturn {

std::vector<Vec3> rest_positions(const Sheet& sheet, const Grid& grid) {
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(grid.vertex_count()));
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) out.push_back(rest_position(sheet, grid, i, j));
  return out;
}

std::vector<std::array<int, 3>> grid_triangles(const Grid& grid, Side side) {
  std::vector<std::array<int, 3>> tris;
  tris.reserve(2 * static_cast<std::size_t>(grid.nx - 1) * static_cast<std::size_t>(grid.ny - 1));
  for (int j = 0; j + 1 < grid.ny; ++j) {
    for (int i = 0; i + 1 < grid.nx; ++i) {
      const int v00 = j * grid.nx + i, v10 = v00 + 1, v01 = v00 + grid.nx, v11 = v01 + 1;
      if (side == Side::back) {
        tris.push_back({v00, v11, v10});
        tris.push_back({v00, v01, v11});
      } else {
        tris.push_back({v00, v10, v11});
        tris.push_back({v00, v11, v01});
      }
    }
  }
  return tris;
}

double surface_area(const Grid& grid, const std::vector<Vec3>& v) {
  double area = 0;
  for (const auto& t : grid_triangles(grid))
    area += 0.5 * norm(cross(v[t[1]] - v[t[0]], v[t[2]] - v[t[0]]));
  return area;
}

}  // namespace pageturn
