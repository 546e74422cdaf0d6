#pragma once
/// @file The grid mesh's rest state and topology. Only positions change from pose
/// to pose; topology and texture coordinates are implied by (nx, ny) and never
/// stored per pose or sent (docs/architecture.md, "Skip what the scene does not
/// need").

#include <array>
#include <vector>

#include "models/core/sheet.hpp"
#include "models/core/vec.hpp"

namespace pageturn {

/// Rest position of vertex (i, j): (W·i/(nx−1), H·j/(ny−1), 0).
inline Vec3 rest_position(const Sheet& s, const Grid& g, int i, int j) {
  return {s.width * i / (g.nx - 1), s.height * j / (g.ny - 1), 0.0};
}

/// Texture coordinate of vertex (i, j): (i/(nx−1), j/(ny−1)).
inline Vec2 texcoord(const Grid& g, int i, int j) {
  return {static_cast<double>(i) / (g.nx - 1), static_cast<double>(j) / (g.ny - 1)};
}

/// All rest positions in grid order.
std::vector<Vec3> rest_positions(const Sheet& sheet, const Grid& grid);

/// Which face of the sheet a triangle or polygon shows.
enum class Side : unsigned char { front, back, beneath };

/// Triangles of the grid, two per cell, counter-clockwise seen from +z at rest
/// (the front, recto side). With `side == Side::back` the same triangles with the
/// opposite winding, for the verso. Each cell (i, j) gives
/// (a, b, c) = (v00, v10, v11) and (v00, v11, v01).
std::vector<std::array<int, 3>> grid_triangles(const Grid& grid, Side side = Side::front);

/// Area of the sheet covered by a grid pose's triangles, summed in 3D.
double surface_area(const Grid& grid, const std::vector<Vec3>& vertices);

}  // namespace pageturn
