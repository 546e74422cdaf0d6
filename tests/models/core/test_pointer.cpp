#include "models/core/pointer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "models/core/error.hpp"

namespace pageturn {
namespace {

constexpr double kPi = std::numbers::pi;

struct Lens {
  Sheet s;
  double w() const { return s.width; }
  double diag() const { return std::hypot(s.width, s.height); }
  bool contains(Vec2 p, double slack = 1e-12) const {
    return norm(p) <= w() * (1 + slack) && norm(p - Vec2{0, s.height}) <= diag() * (1 + slack);
  }
  /// Points on the lens boundary: the arc of |p| = W inside the second disc and
  /// the arc of |p − A| = diag inside the first.
  std::vector<Vec2> boundary(int n) const {
    std::vector<Vec2> out;
    for (int k = 0; k <= n; ++k) {
      const double t = 2 * kPi * k / n;
      const Vec2 p1{w() * std::cos(t), w() * std::sin(t)};
      if (contains(p1)) out.push_back(p1);
      const Vec2 p2{diag() * std::cos(t), s.height + diag() * std::sin(t)};
      if (contains(p2)) out.push_back(p2);
    }
    return out;
  }
};

TEST(ConstrainCorner, PointsInsideTheLensAreUnchanged) {
  const Lens lens{{0.15, 0.22}};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(-0.15, 0.15), uy(-0.15, 0.15);
  int inside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 p{ux(rng), uy(rng)};
    if (!lens.contains(p, -1e-9)) continue;
    ++inside;
    bool mapped = true;
    const Vec2 q = constrain_corner(lens.s, p, &mapped);
    EXPECT_FALSE(mapped);
    EXPECT_EQ(q.x, p.x);
    EXPECT_EQ(q.y, p.y);
  }
  EXPECT_GT(inside, 500);  // the check really ran
}

TEST(ConstrainCorner, OutsidePointsGoToTheNearestPointOfTheLens) {
  // For a convex set, q is the projection of p iff (p − q)·(z − q) ≤ 0 for every
  // z in the set; it suffices to check z on the boundary.
  for (const Sheet s : {Sheet{0.15, 0.22}, Sheet{0.3, 0.2}, Sheet{0.1, 0.1}}) {
    const Lens lens{s};
    const auto boundary = lens.boundary(20000);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    int outside = 0;
    for (int k = 0; k < 400; ++k) {
      const Vec2 p{u(rng) * s.width, u(rng) * s.height};
      bool mapped = false;
      const Vec2 q = constrain_corner(s, p, &mapped);
      ASSERT_TRUE(lens.contains(q)) << p.x << "," << p.y;
      if (lens.contains(p)) continue;
      ++outside;
      EXPECT_TRUE(mapped);
      double worst = -INFINITY;
      for (const Vec2 z : boundary) worst = std::max(worst, dot(p - q, z - q));
      EXPECT_LE(worst, 1e-12 * s.width * s.width * 16) << "p=" << p.x << "," << p.y;
    }
    EXPECT_GT(outside, 200);
  }
}

TEST(ConstrainCorner, FarAwayPointersAndTheCircleIntersections) {
  const Sheet s{0.15, 0.22};
  // Far to the right and below: both circles bind, the answer is C = (W, 0).
  Vec2 q = constrain_corner(s, {1e6, -1e6});
  EXPECT_NEAR(q.x, 0.15, 1e-12);
  EXPECT_NEAR(q.y, 0.0, 1e-12);
  // Far to the left and below: (−W, 0), the end of a turn.
  q = constrain_corner(s, {-1e300, -1e300});
  EXPECT_NEAR(q.x, -0.15, 1e-12);
  EXPECT_NEAR(q.y, 0.0, 1e-12);
  // Far up: onto the arc of radius W about the spine's foot.
  q = constrain_corner(s, {0.0, 1e9});
  EXPECT_NEAR(q.x, 0.0, 1e-12);
  EXPECT_NEAR(q.y, 0.15, 1e-12);
}

TEST(ConstrainCorner, NonFinitePointersAreRefused) {
  const Sheet s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(constrain_corner(s, {nan, 0}), InvalidInput);
  EXPECT_THROW(constrain_corner(s, {0, inf}), InvalidInput);
  EXPECT_THROW(target_for(s, {-inf, 0, Corner::top}), InvalidInput);
  EXPECT_THROW(planar_target_for(s, {0, nan, Corner::bottom}), InvalidInput);
}

TEST(HeightHeuristic, EndsValuesAndNeverTears) {
  const double w = 0.15;
  EXPECT_EQ(corner_height(w, w), 0.0);
  EXPECT_NEAR(corner_height(w, 0.0), 2 * w / kPi, 1e-15);
  double prev = 0;
  for (int k = 0; k <= 1000; ++k) {
    const double rho = w * k / 1000;
    const double z = corner_height(w, rho);
    const double b = wrap_angle(w, rho);
    ASSERT_GE(z, 0);
    // The chord of an arc of length W and angle β: ρ² + z² = (W sinc(β/2))² ≤ W².
    const double chord = b > 0 ? w * std::sin(b / 2) / (b / 2) : w;
    EXPECT_NEAR(std::hypot(rho, z), chord, 1e-12);
    EXPECT_LE(std::hypot(rho, z), w * (1 + 1e-15));
    if (rho > 0 && rho < w) {
      EXPECT_NEAR(std::sin(b) / b, rho / w, 1e-13);
    }
    // Continuous, though not Lipschitz: near rest z ≈ (W/2)·√(6(1 − ρ/W)).
    if (k > 0) {
      EXPECT_LT(std::abs(z - prev), 2 * std::sqrt(w * w / 1000)) << "continuous";
    }
    prev = z;
  }
}

TEST(Target, TopCornerIsTheBottomCornerMirrored) {
  const Sheet s{0.15, 0.22};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int k = 0; k < 200; ++k) {
    const double x = u(rng), y = u(rng);
    const Target b = target_for(s, {x, y, Corner::bottom});
    const Target t = target_for(s, {x, s.height - y, Corner::top});
    EXPECT_EQ(t.corner, Corner::top);
    EXPECT_NEAR(t.position.x, b.position.x, 1e-15);
    EXPECT_NEAR(t.position.y, b.position.y, 1e-15);
    EXPECT_NEAR(t.position.z, b.position.z, 1e-15);
    const Vec3 tb = t.book(s);
    EXPECT_NEAR(tb.y, s.height - b.position.y, 1e-15);
    EXPECT_EQ(t.mapped, b.mapped);
  }
}

}  // namespace
}  // namespace pageturn
