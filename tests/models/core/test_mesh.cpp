#include "models/core/mesh.hpp"

#include <gtest/gtest.h>

#include <set>

namespace pageturn {
namespace {

TEST(Mesh, RestPositionsAndTexcoordsFollowTheGridConvention) {
  const Sheet s{0.15, 0.22};
  const Grid g{5, 7};
  const auto v = rest_positions(s, g);
  ASSERT_EQ(v.size(), 35u);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const Vec3 p = v[j * g.nx + i];  // index = j·nx + i, i fastest
      EXPECT_DOUBLE_EQ(p.x, 0.15 * i / 4);
      EXPECT_DOUBLE_EQ(p.y, 0.22 * j / 6);
      EXPECT_EQ(p.z, 0.0);
      const Vec2 t = texcoord(g, i, j);
      EXPECT_DOUBLE_EQ(t.x, i / 4.0);
      EXPECT_DOUBLE_EQ(t.y, j / 6.0);
    }
}

TEST(Mesh, TrianglesCoverTheSheetOnceWithBothWindings) {
  const Sheet s{0.15, 0.22};
  const Grid g{6, 4};
  const auto v = rest_positions(s, g);
  const auto front = grid_triangles(g, Side::front);
  const auto back = grid_triangles(g, Side::back);
  ASSERT_EQ(front.size(), 2u * 5 * 3);
  ASSERT_EQ(back.size(), front.size());
  double area = 0;
  for (std::size_t k = 0; k < front.size(); ++k) {
    const auto& t = front[k];
    const double z = cross(v[t[1]] - v[t[0]], v[t[2]] - v[t[0]]).z;
    EXPECT_GT(z, 0) << "front triangles are counter-clockwise from +z";
    area += 0.5 * z;
    const auto& b = back[k];
    EXPECT_LT(cross(v[b[1]] - v[b[0]], v[b[2]] - v[b[0]]).z, 0);
    EXPECT_EQ(std::set<int>(t.begin(), t.end()), std::set<int>(b.begin(), b.end()));
  }
  EXPECT_NEAR(area, 0.15 * 0.22, 1e-15);
  EXPECT_NEAR(surface_area(g, v), 0.15 * 0.22, 1e-15);
}

}  // namespace
}  // namespace pageturn
