#include "models/geometric/cylinder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace pageturn {
using namespace pageturn::geometric;
namespace {

/// The total turning of the profile, from the first to the last segment: for a
/// circular arc of angle β sampled by n segments it is β(1 − 1/n).
double turning(const Pose& p, int nx) {
  const Vec3 a = p.vertices[1] - p.vertices[0];
  const Vec3 b = p.vertices[nx - 1] - p.vertices[nx - 2];
  return std::acos(std::clamp(dot(a, b) / (norm(a) * norm(b)), -1.0, 1.0));
}

TEST(Cylinder, RadiusShrinksToTheMidpointAndGrowsAgainFlatAtBothEnds) {
  ModelOptions o;
  o.grid = {101, 3};
  Cylinder m(o);
  const double w = o.sheet.width;
  Pose p;
  double prev_radius = INFINITY;
  bool past_mid = false;
  for (int k = 0; k <= 60; ++k) {
    const double x = w - 2 * w * k / 60.0;
    m.pose({x, 0.0}, p);
    const double beta = turning(p, o.grid.nx) / (1 - 1.0 / (o.grid.nx - 1));
    const double radius = beta > 1e-9 ? w / beta : INFINITY;
    if (k == 0 || k == 60) {
      EXPECT_LT(beta, 1e-9) << "flat at both ends";
      continue;
    }
    if (x > 1e-12) {
      EXPECT_LT(radius, prev_radius) << "shrinks towards the midpoint, x=" << x;
    } else if (x < -1e-12) {
      if (past_mid) {
        EXPECT_GT(radius, prev_radius) << "grows after it, x=" << x;
      }
      past_mid = true;
    } else {
      EXPECT_NEAR(radius, w / std::numbers::pi, 1e-6 * w) << "a half cylinder at the midpoint";
    }
    prev_radius = radius;
  }
}

TEST(Cylinder, OnlyXControlsThePoseAndTheCornerFollowsIt) {
  ModelOptions o;
  o.grid = {40, 50};
  Cylinder m(o);
  Pose a, b;
  for (double x = -0.14; x <= 0.14; x += 0.01) {
    m.pose({x, 0.0}, a);
    m.pose({x, 0.03}, b);
    ASSERT_TRUE(a.rows_identical);
    for (std::size_t k = 0; k < a.vertices.size(); ++k) EXPECT_EQ(a.vertices[k].x, b.vertices[k].x);
    const Vec3 c = a.vertices[o.grid.nx - 1];
    EXPECT_NEAR(c.x, x, 1e-12);
    EXPECT_NEAR(c.z, corner_height(o.sheet.width, std::abs(x)), 1e-12)
        << "the corner height is the shared heuristic";
    // Every row repeats the profile.
    for (int j = 1; j < o.grid.ny; ++j)
      for (int i = 0; i < o.grid.nx; ++i) {
        EXPECT_EQ(a.vertices[j * o.grid.nx + i].x, a.vertices[i].x);
        EXPECT_EQ(a.vertices[j * o.grid.nx + i].z, a.vertices[i].z);
      }
  }
}

TEST(Cylinder, ArcLengthIsExactAlongTheProfile) {
  // Each profile point lies at arc length s on a circle of radius W/β: the chord
  // between neighbours is 2r sin(h/2r) exactly.
  ModelOptions o;
  o.grid = {50, 2};
  Cylinder m(o);
  Pose p;
  for (double x : {0.1, 0.02, -0.03, -0.12}) {
    m.pose({x, 0.0}, p);
    const double beta = wrap_angle(o.sheet.width, std::abs(x));
    const double r = o.sheet.width / beta, h = o.sheet.width / (o.grid.nx - 1);
    for (int i = 0; i + 1 < o.grid.nx; ++i)
      EXPECT_NEAR(norm(p.vertices[i + 1] - p.vertices[i]), 2 * r * std::sin(h / (2 * r)), 1e-13);
  }
}

}  // namespace
}  // namespace pageturn
