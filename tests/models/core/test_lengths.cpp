// Giving a blended grid pose back its lengths (models/core/lengths.hpp): a
// vertex-wise blend of two rolls of one sheet is shortened where the curl
// moves; restored, every edge and diagonal has the blended length again, the
// held vertices have not moved, nothing is below the stack, and a pose that
// already keeps its lengths is left as it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "models/core/lengths.hpp"

namespace pageturn {
namespace {

constexpr double kW = 0.15, kH = 0.22;

/// The sheet flat up to x0, then rolled up over a cylinder of radius r about
/// a line parallel to the spine (an isometry: every length of the sheet kept).
std::vector<Vec3> roll(const Grid& g, double x0, double r) {
  std::vector<Vec3> out;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double x = kW * i / (g.nx - 1), y = kH * j / (g.ny - 1);
      if (x <= x0) {
        out.push_back({x, y, 0});
      } else {
        const double a = (x - x0) / r;
        out.push_back({x0 + r * std::sin(a), y, r * (1 - std::cos(a))});
      }
    }
  return out;
}

double worst_strain(const GridLengths& c, const std::vector<Vec3>& v,
                    const std::vector<double>& lengths) {
  std::vector<double> now;
  c.measure(v, now);
  double w = 0;
  for (std::size_t k = 0; k < now.size(); ++k) w = std::max(w, std::abs(now[k] / lengths[k] - 1));
  return w;
}

std::vector<int> held(const Grid& g) {
  std::vector<int> f;
  for (int j = 0; j < g.ny; ++j) f.push_back(j * g.nx);
  f.push_back(g.nx - 1);
  return f;
}

TEST(GridLengths, CountsEveryEdgeAndBothDiagonalsOfEveryCell) {
  const Grid g{9, 13};
  EXPECT_EQ(GridLengths(g).size(), static_cast<std::size_t>(2 * 9 * 13 - 9 - 13 + 2 * 8 * 12));
  std::vector<double> flat;
  GridLengths(g).measure(roll(g, kW, 1), flat);
  const double hx = kW / 8, hy = kH / 12, d = std::hypot(hx, hy);
  for (double l : flat)
    EXPECT_TRUE(std::abs(l - hx) < 1e-15 || std::abs(l - hy) < 1e-15 || std::abs(l - d) < 1e-15)
        << l;
}

TEST(GridLengths, ABlendAcrossAMovingCurlGetsItsLengthsBack) {
  // Two poses of one sheet, the curl 3 cm apart: the vertex-wise blend cuts
  // across the curl and shortens edges there by several per cent.
  const Grid g{9, 13};
  GridLengths c(g);
  const auto p = roll(g, 0.05, 0.03), q = roll(g, 0.08, 0.03);
  std::vector<Vec3> blend(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) blend[k] = 0.5 * p[k] + 0.5 * q[k];
  // Both rolls keep every length, so the blended lengths are the flat sheet's.
  std::vector<double> lengths(c.size(), 0.0);
  c.accumulate(p, 0.5, lengths);
  c.accumulate(q, 0.5, lengths);
  const double before = worst_strain(c, blend, lengths);
  EXPECT_GT(before, 0.05) << "the blend is not shortened: the test no longer exercises the mend";
  // The held corner goes where the blend puts it (between the two rolls' corners).
  const auto fixed = held(g);
  std::vector<Vec3> mended = blend;
  // To paper's strain limit (1%) in the sweeps the server allows (40).
  const auto r = c.restore(mended, lengths, fixed, true, 0.01, 40);
  std::printf("blend %.1f%% short, restored to %.3f%% in %d sweeps\n", 100 * before, 100 * r.worst,
              r.sweeps);
  EXPECT_LE(r.worst, 0.01);
  EXPECT_LE(worst_strain(c, mended, lengths), 0.01);
  for (int k : fixed) {
    EXPECT_EQ(mended[k].x, blend[k].x);
    EXPECT_EQ(mended[k].y, blend[k].y);
    EXPECT_EQ(mended[k].z, blend[k].z);
  }
  for (const Vec3& v : mended) EXPECT_GE(v.z, 0.0);
  // A mend, not a new pose: no vertex is moved farther than the two rolls differ.
  double spread = 0, moved = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    spread = std::max(spread, norm(p[k] - q[k]));
    moved = std::max(moved, norm(mended[k] - blend[k]));
  }
  EXPECT_LT(moved, spread);
}

TEST(GridLengths, APoseThatKeepsItsLengthsIsLeftAsItIs) {
  const Grid g{9, 13};
  GridLengths c(g);
  const auto p = roll(g, 0.07, 0.02);
  std::vector<double> lengths;
  c.measure(p, lengths);
  std::vector<Vec3> same = p;
  const auto r = c.restore(same, lengths, held(g), true, 1e-9, 40);
  EXPECT_EQ(r.sweeps, 0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    EXPECT_EQ(same[k].x, p[k].x);
    EXPECT_EQ(same[k].z, p[k].z);
  }
}

TEST(GridLengths, NoVertexEndsBelowTheStack) {
  // Lengths longer than the flat sheet's (a stretched table) with the free
  // column pushed down: the mend keeps every free vertex at z >= 0.
  const Grid g{5, 5};
  GridLengths c(g);
  auto p = roll(g, kW, 1);
  std::vector<double> lengths;
  c.measure(p, lengths);
  for (double& l : lengths) l *= 1.02;
  for (int j = 0; j < g.ny; ++j) p[static_cast<std::size_t>(j * g.nx + 2)].z = -0.01;
  c.restore(p, lengths, held(g), true, 1e-6, 100);
  for (const Vec3& v : p) EXPECT_GE(v.z, 0.0);
}

}  // namespace
}  // namespace pageturn
