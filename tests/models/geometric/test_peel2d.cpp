#include "models/geometric/peel2d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/core/error.hpp"
#include "tests/models/pose_checks.hpp"

namespace pageturn {
using namespace pageturn::geometric;
namespace {

using test::signed_area;

const Polygon* find(const Pose& p, Side s) {
  for (const auto& poly : p.polygons)
    if (poly.side == s) return &poly;
  return nullptr;
}

class Peel2dTest : public ::testing::Test {
 protected:
  Pose at(double x, double y, Corner c = Corner::bottom) {
    Pose p;
    model.pose({x, y, c}, p);
    return p;
  }
  /// Pointers strictly inside the lens, away from the rest corner.
  std::vector<Vec2> inside(int n) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> ux(-0.15, 0.15), uy(-0.1, 0.15);
    std::vector<Vec2> out;
    while (static_cast<int>(out.size()) < n) {
      const Vec2 p{ux(rng), uy(rng)};
      bool mapped = false;
      constrain_corner(o.sheet, p, &mapped);
      if (!mapped && norm(p - Vec2{0.15, 0}) > 1e-3) out.push_back(p);
    }
    return out;
  }
  ModelOptions o;
  Peel2d model{o};
};

TEST_F(Peel2dTest, CreaseIsThePerpendicularBisectorOfCornerAndPointer) {
  const Vec2 c{o.sheet.width, 0};
  for (const Vec2 p : inside(300)) {
    const Pose pose = at(p.x, p.y);
    ASSERT_TRUE(pose.crease.present);
    for (const Vec2 e : {pose.crease.from, pose.crease.to})
      EXPECT_NEAR(norm(e - c), norm(e - p), 1e-12);
    EXPECT_NEAR(dot(pose.crease.to - pose.crease.from, c - p), 0.0, 1e-12);
    // The crease's ends are on the page's border.
    for (const Vec2 e : {pose.crease.from, pose.crease.to}) {
      const bool on_border = std::abs(e.x) < 1e-12 || std::abs(e.x - o.sheet.width) < 1e-12 ||
                             std::abs(e.y) < 1e-12 || std::abs(e.y - o.sheet.height) < 1e-12;
      EXPECT_TRUE(on_border);
    }
  }
}

TEST_F(Peel2dTest, FlapIsCongruentToTheRegionItCameFromAndAreasAreConserved) {
  const double page = o.sheet.width * o.sheet.height;
  const Vec2 c{o.sheet.width, 0};
  for (const Vec2 p : inside(300)) {
    const Pose pose = at(p.x, p.y);
    const Polygon* front = find(pose, Side::front);
    const Polygon* back = find(pose, Side::back);
    const Polygon* beneath = find(pose, Side::beneath);
    ASSERT_TRUE(back && beneath);
    ASSERT_EQ(back->points.size(), beneath->points.size());
    const double a_front = front ? signed_area(front->points) : 0.0;
    const double a_back = signed_area(back->points), a_beneath = signed_area(beneath->points);
    EXPECT_GT(a_back, 0);  // every polygon counter-clockwise from +z
    EXPECT_GE(a_front, 0);
    EXPECT_NEAR(a_back, a_beneath, 1e-14);
    EXPECT_NEAR(a_front + a_beneath, page, 1e-14);
    // The flap is the revealed region reflected across the crease: same texture
    // coordinates, and its points are the mirror images (in reverse order).
    const std::size_t n = back->points.size();
    const Vec2 nrm = (1.0 / norm(c - p)) * (c - p);
    const Vec2 mid = 0.5 * (c + p);
    bool has_tip = false;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 q = beneath->points[n - 1 - k];
      const double s = dot(Vec2{q.x, q.y} - mid, nrm);
      const Vec2 r = Vec2{q.x, q.y} - 2 * s * nrm;
      EXPECT_NEAR(back->points[k].x, r.x, 1e-12);
      EXPECT_NEAR(back->points[k].y, r.y, 1e-12);
      EXPECT_EQ(back->uv[k].x, beneath->uv[n - 1 - k].x);
      EXPECT_EQ(back->uv[k].y, beneath->uv[n - 1 - k].y);
      EXPECT_NEAR(beneath->uv[k].x, beneath->points[k].x / o.sheet.width, 1e-12);
      has_tip |= norm(Vec2{back->points[k].x, back->points[k].y} - p) < 1e-12;
    }
    EXPECT_TRUE(has_tip) << "the corner C lands on the pointer P";
  }
}

TEST_F(Peel2dTest, TriangleWhenTheCreaseMeetsTheRightEdgeQuadrilateralWhenTheTop) {
  // Fig. 2(a): a small dog-ear, the crease crosses BC: the triangle PRS.
  Pose p = at(0.12, 0.02);
  ASSERT_EQ(find(p, Side::beneath)->points.size(), 3u);
  EXPECT_NEAR(p.crease.to.x, o.sheet.width, 1e-12);
  // Fig. 2(b): far into the turn, the crease crosses AB: the quadrilateral PQRS.
  p = at(-0.05, 0.01);
  ASSERT_EQ(find(p, Side::beneath)->points.size(), 4u);
  EXPECT_NEAR(p.crease.to.y, o.sheet.height, 1e-12);
  EXPECT_NEAR(p.crease.from.y, 0.0, 1e-12);
}

TEST_F(Peel2dTest, RestAndEndOfTheTurn) {
  Pose p = at(o.sheet.width, 0);
  ASSERT_EQ(p.polygons.size(), 1u);
  EXPECT_EQ(p.polygons[0].side, Side::front);
  EXPECT_NEAR(signed_area(p.polygons[0].points), o.sheet.width * o.sheet.height, 1e-15);
  EXPECT_FALSE(p.crease.present);
  p = at(-o.sheet.width, 0);
  EXPECT_EQ(find(p, Side::front), nullptr);
  const Polygon* back = find(p, Side::back);
  ASSERT_TRUE(back);
  for (std::size_t k = 0; k < back->points.size(); ++k) {
    // Turned flat: material point (u W, v H) lies at (−u W, v H).
    EXPECT_NEAR(back->points[k].x, -back->uv[k].x * o.sheet.width, 1e-12);
    EXPECT_NEAR(back->points[k].y, back->uv[k].y * o.sheet.height, 1e-12);
  }
  EXPECT_DOUBLE_EQ(p.progress, 1.0);
}

TEST_F(Peel2dTest, TopCornerIsMirroredAndPointersOutsideAreMapped) {
  const double h = o.sheet.height;
  for (const Vec2 q : inside(50)) {
    const Pose b = at(q.x, q.y);
    const Pose t = at(q.x, h - q.y, Corner::top);
    ASSERT_EQ(b.polygons.size(), t.polygons.size());
    for (std::size_t k = 0; k < b.polygons.size(); ++k) {
      EXPECT_NEAR(signed_area(b.polygons[k].points), signed_area(t.polygons[k].points), 1e-14);
      EXPECT_EQ(b.polygons[k].side, t.polygons[k].side);
    }
  }
  // Far outside: mapped onto the arc, still a valid fold that keeps the spine.
  const Pose p = at(0.0, 5.0);
  EXPECT_TRUE(p.target.mapped);
  EXPECT_NEAR(norm(p.target.planar), o.sheet.width, 1e-12);
  const Polygon* front = find(p, Side::front);
  ASSERT_TRUE(front);
  EXPECT_THROW(at(std::nan(""), 0), InvalidInput);
}

}  // namespace
}  // namespace pageturn
