#include "models/geometric/cone.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "models/geometric/cylinder.hpp"
#include "tests/models/pose_checks.hpp"

namespace pageturn {
using namespace pageturn::geometric;
namespace {

TEST(Cone, CornerLiesOverThePointerWhereTheConeReachesIt) {
  ModelOptions o;
  o.grid = {30, 44};
  Cone m(o);
  const double w = o.sheet.width;
  Pose p;
  int checked = 0;
  // The reachable region of a cone touching the spine: the corner can climb the
  // page by up to about a quarter of the way back from the outer edge.
  for (double x = -0.95 * w; x <= 0.95 * w; x += 0.05 * w)
    for (double f = 0.0; f <= 1.0; f += 0.25) {
      const double y = f * 0.25 * (w - std::abs(x));
      m.pose({x, y}, p);
      const Vec3 c = p.vertices[o.grid.nx - 1];
      EXPECT_NEAR(c.x, x, 1e-9) << x << "," << y;
      EXPECT_NEAR(c.y, y, 1e-9) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 150);
}

// The fit works on a closed form of the corner; it must be the corner of the
// vertex map, and its Jacobian must be the derivative of it.
TEST(Cone, ClosedFormCornerAndItsJacobian) {
  const double w = 0.15;
  int checked = 0;
  for (double b : {0.0, 1e-6, 5e-4, 2e-3, 0.1, 0.5, 1.0, 1.4, 1.5707})
    for (double t : {0.0, 1e-5, 0.01, 0.3, 0.7, 0.999, 1.0}) {
      const auto j = cone_detail::corner_and_jacobian(w, b, t);
      const Vec2 ref = cone_detail::corner_by_wrap(w, b, t);
      EXPECT_NEAR(j.p.x, ref.x, 1e-12 * w) << b << "," << t;
      EXPECT_NEAR(j.p.y, ref.y, 1e-12 * w) << b << "," << t;
      // Central differences inside the box (one-sided at its edges).
      const double h = 1e-6;
      const double bp = std::min(b + h, 1.5707963267948), bm = std::max(b - h, 0.0);
      const double tp = std::min(t + h, 1.0), tm = std::max(t - h, 0.0);
      const Vec2 fb = (1.0 / (bp - bm)) * (cone_detail::corner_and_jacobian(w, bp, t).p -
                                           cone_detail::corner_and_jacobian(w, bm, t).p);
      const Vec2 ft = (1.0 / (tp - tm)) * (cone_detail::corner_and_jacobian(w, b, tp).p -
                                           cone_detail::corner_and_jacobian(w, b, tm).p);
      const double scale = 1e-5 * w + 1e-4 * (norm(fb) + norm(ft));
      EXPECT_NEAR(j.d_b.x, fb.x, scale) << b << "," << t;
      EXPECT_NEAR(j.d_b.y, fb.y, scale) << b << "," << t;
      EXPECT_NEAR(j.d_t.x, ft.x, scale) << b << "," << t;
      EXPECT_NEAR(j.d_t.y, ft.y, scale) << b << "," << t;
      if (t > 0.1 && b > 0.05 && b < 1.5) {  // at b = π/2 the wrap range u_top − b/2 closes
        EXPECT_GT(norm(j.d_b), 1e-3 * w) << "a real derivative, not zero";
        EXPECT_GT(norm(j.d_t), 1e-3 * w);
      }
      ++checked;
    }
  EXPECT_EQ(checked, 63);
}

TEST(Cone, BothXAndYOfThePointerSetThePose) {
  ModelOptions o;
  Cone m(o);
  Pose a, b;
  m.pose({0.05, 0.0}, a);
  m.pose({0.05, 0.02}, b);
  EXPECT_GT(test::max_distance(a.vertices, b.vertices), 1e-3);
  const auto sa = m.shape_for({0.05, 0.0}), sb = m.shape_for({0.05, 0.02});
  EXPECT_EQ(sa.b, 0.0) << "no climb: the apex is at infinity (a cylinder)";
  EXPECT_GT(sb.b, 0.0) << "climbing brings the apex up the spine";
  // Only the grabbed corner is lifted ahead (Section 3.2): the top of the outer
  // edge lags behind the corner.
  const Grid& g = o.grid;
  EXPECT_GT(b.vertices[g.nx - 1].z, b.vertices[g.vertex_count() - 1].z);
}

TEST(Cone, WithoutClimbItIsTheCylinder) {
  ModelOptions o;
  o.grid = {25, 30};
  Cone cone(o);
  Cylinder cyl(o);
  Pose a, b;
  for (double x = -0.15; x <= 0.15; x += 0.01) {
    cone.pose({x, 0.0}, a);
    cyl.pose({x, 0.0}, b);
    EXPECT_LE(test::max_distance(a.vertices, b.vertices), 1e-9) << x;
  }
}

TEST(Cone, UnreachablePointersGetTheNearestReachableCorner) {
  ModelOptions o;
  Cone m(o);
  Pose p;
  // Straight up the outer edge: no smooth wrap touching the spine gets there.
  m.pose({0.14, 0.1}, p);
  const Vec3 c = p.vertices[o.grid.nx - 1];
  const double miss = std::hypot(c.x - 0.14, c.y - 0.1);
  EXPECT_GT(miss, 1e-3);
  EXPECT_NEAR(norm(p.target.position - c), 0.0, 1e-12) << "the target says where it went";
  // Nearest among a scan of nearby reachable poses.
  for (double x = 0.0; x <= 0.15; x += 0.005)
    for (double y = 0.0; y <= 0.1; y += 0.005) {
      Pose q;
      m.pose({x, y}, q);
      const Vec3 d = q.vertices[o.grid.nx - 1];
      EXPECT_GE(std::hypot(d.x - 0.14, d.y - 0.1), miss - 2e-3) << x << "," << y;
    }
}

}  // namespace
}  // namespace pageturn
