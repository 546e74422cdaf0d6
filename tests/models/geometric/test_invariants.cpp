// Invariants every grid model must keep, over every geometric model and several
// grids: parameterised tests, one invariant over every model and grid.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>

#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "tests/models/pose_checks.hpp"

namespace pageturn {
namespace {

using test::max_distance;
using test::max_edge_strain;
using test::min_z;

using Param = std::tuple<std::string, Grid>;

class GridModel : public ::testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    options.grid = std::get<1>(GetParam());
    model = make_model(std::get<0>(GetParam()), options);
  }
  Pose at(double x, double y, Corner c = Corner::bottom) {
    Pose p;
    model->pose(Pointer{x, y, c}, p);
    return p;
  }
  /// Pointers over and around the page, many of them outside the lens.
  std::vector<Pointer> pointers(int n, unsigned seed = 7) const {
    std::mt19937 rng(seed);
    const double w = options.sheet.width, h = options.sheet.height;
    std::uniform_real_distribution<double> ux(-1.2 * w, 1.2 * w), uy(-0.3 * h, 1.2 * h);
    std::vector<Pointer> out;
    for (int k = 0; k < n; ++k)
      out.push_back({ux(rng), uy(rng), k % 3 == 0 ? Corner::top : Corner::bottom});
    return out;
  }
  ModelOptions options;
  std::unique_ptr<PageModel> model;
};

TEST_P(GridModel, FlatAtRestAtTheStart) {
  const auto rest = rest_positions(options.sheet, options.grid);
  for (Corner c : {Corner::bottom, Corner::top}) {
    const double y = c == Corner::top ? options.sheet.height : 0.0;
    const Pose p = at(options.sheet.width, y, c);
    ASSERT_EQ(p.vertices.size(), rest.size());
    EXPECT_LE(max_distance(p.vertices, rest), 1e-12);
    EXPECT_DOUBLE_EQ(p.progress, 0.0);
  }
  Pose free;
  model->pose_free(free);
  EXPECT_LE(max_distance(free.vertices, rest), 1e-12);
}

TEST_P(GridModel, FlatAndMirroredAtTheEnd) {
  auto mirrored = rest_positions(options.sheet, options.grid);
  for (auto& v : mirrored) v.x = -v.x;
  for (Corner c : {Corner::bottom, Corner::top}) {
    const double y = c == Corner::top ? options.sheet.height : 0.0;
    const Pose p = at(-options.sheet.width, y, c);
    EXPECT_LE(max_distance(p.vertices, mirrored), 1e-9 * options.sheet.width);
    EXPECT_DOUBLE_EQ(p.progress, 1.0);
  }
}

TEST_P(GridModel, SpineStaysOnTheYAxisAndNothingGoesThroughTheBook) {
  const Grid& g = options.grid;
  for (const Pointer& q : pointers(300)) {
    const Pose p = at(q.x, q.y, q.corner);
    ASSERT_TRUE(finite(p));
    for (int j = 0; j < g.ny; ++j) {
      const Vec3 s = p.vertices[j * g.nx];
      ASSERT_EQ(s.x, 0.0);
      ASSERT_EQ(s.z, 0.0);
      ASSERT_NEAR(s.y, options.sheet.height * j / (g.ny - 1), 1e-12);
    }
    ASSERT_GE(min_z(p.vertices), -1e-12) << q.x << "," << q.y;
  }
}

TEST_P(GridModel, TheCornerIsWhereTheTargetSays) {
  const Grid& g = options.grid;
  for (const Pointer& q : pointers(200)) {
    const Pose p = at(q.x, q.y, q.corner);
    const int corner = q.corner == Corner::top ? g.vertex_count() - 1 : g.nx - 1;
    const Vec3 t = p.target.book(options.sheet);
    EXPECT_LE(norm(p.vertices[corner] - t), 1e-9) << q.x << "," << q.y;
  }
}

TEST_P(GridModel, TopCornerIsTheBottomCornerMirrored) {
  const Grid& g = options.grid;
  const double h = options.sheet.height;
  for (const Pointer& q : pointers(60, 11)) {
    const Pose b = at(q.x, q.y, Corner::bottom);
    const Pose t = at(q.x, h - q.y, Corner::top);
    double worst = 0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        Vec3 m = b.vertices[(g.ny - 1 - j) * g.nx + i];
        m.y = h - m.y;
        worst = std::max(worst, norm(m - t.vertices[j * g.nx + i]));
      }
    EXPECT_LE(worst, 1e-9 * options.sheet.width) << q.x << "," << q.y;
  }
}

TEST_P(GridModel, ASmallMoveOfThePointerMovesTheMeshALittle) {
  const double w = options.sheet.width;
  int checked = 0;
  for (const Pointer& q : pointers(150, 5)) {
    const Pose a = at(q.x, q.y, q.corner);
    const Pose b = at(q.x + 1e-7, q.y - 1e-7, q.corner);
    const Pose c = at(q.x + 1e-10, q.y - 1e-10, q.corner);
    // The height heuristic grows like √ε from rest, so the bound is not linear.
    EXPECT_LE(max_distance(a.vertices, b.vertices), 2e-3 * w) << q.x << "," << q.y;
    EXPECT_LE(max_distance(a.vertices, c.vertices), 1e-4 * w) << q.x << "," << q.y;
    ++checked;
  }
  EXPECT_EQ(checked, 150);
}

TEST_P(GridModel, ScalingThePageScalesThePose) {
  const double k = 2.5;
  ModelOptions big = options;
  big.sheet = {options.sheet.width * k, options.sheet.height * k};
  auto scaled = make_model(model->name(), big);
  for (const Pointer& q : pointers(40, 13)) {
    const Pose a = at(q.x, q.y, q.corner);
    Pose b;
    scaled->pose({q.x * k, q.y * k, q.corner}, b);
    for (auto& v : b.vertices) v = (1.0 / k) * v;
    // Where the cone cannot reach the pointer it minimises a distance, which fixes
    // its parameters only to about √ε ≈ 1.5e-8: a few nanometres here.
    EXPECT_LE(max_distance(a.vertices, b.vertices), 5e-8 * options.sheet.width);
  }
}

TEST_P(GridModel, DegeneratePointersGiveAValidPoseOrAClearError) {
  const double w = options.sheet.width, h = options.sheet.height;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Pointer valid[] = {{w, 0},
                           {0, 0},
                           {0, h},
                           {0, 0.5 * h},
                           {0, -h},
                           {-w, 0},
                           {1e12, 3},
                           {-1e12, -1},
                           {w, h},
                           {0.5 * w, 1e-300},
                           {w, 0, Corner::top},
                           {w * (1 - 1e-15), 1e-15},
                           {-w, 1e-9}};
  for (const Pointer& q : valid) {
    Pose p;
    ASSERT_NO_THROW(model->pose(q, p)) << q.x << "," << q.y;
    EXPECT_TRUE(finite(p)) << q.x << "," << q.y;
    EXPECT_EQ(p.vertices.size(), static_cast<std::size_t>(options.grid.vertex_count()));
  }
  Pose p;
  EXPECT_THROW(model->pose({nan, 0}, p), InvalidInput);
  EXPECT_THROW(model->pose({0, inf}, p), InvalidInput);
  EXPECT_THROW(model->pose({-inf, -inf}, p), InvalidInput);
}

const Grid kGrids[] = {{2, 2}, {5, 7}, {16, 24}, {33, 17}, {100, 100}};

std::string name_of(const ::testing::TestParamInfo<Param>& info) {
  std::string n = std::get<0>(info.param) + "_" + std::to_string(std::get<1>(info.param).nx) + "x" +
                  std::to_string(std::get<1>(info.param).ny);
  for (auto& ch : n)
    if (ch == '-') ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Geometric, GridModel,
                         ::testing::Combine(::testing::Values("peel3d", "cylinder", "cone"),
                                            ::testing::ValuesIn(kGrids)),
                         name_of);

// Wrapping models are isometries of the sheet, sampled: at 100×100 every grid edge
// keeps its rest length to 1e-3 at many poses, and the chord error (an edge is
// the chord of a curved arc) falls like h² as the grid is refined.
class Wrapping : public ::testing::TestWithParam<std::string> {};

TEST_P(Wrapping, IsometricAt100x100AtManyPoses) {
  ModelOptions o;
  o.grid = {100, 100};
  auto m = make_model(GetParam(), o);
  Pose p;
  double worst = 0;
  int poses = 0;
  for (double x = -0.15; x <= 0.15; x += 0.0075)
    for (double y = 0; y <= 0.12; y += 0.02) {
      m->pose({x, y}, p);
      worst = std::max(worst, max_edge_strain(o.sheet, o.grid, p.vertices));
      ++poses;
    }
  EXPECT_GT(poses, 200);
  EXPECT_LE(worst, 1e-3) << GetParam();
  EXPECT_GT(worst, 0.0) << "a curved pose samples chords, never exactly isometric";
}

TEST_P(Wrapping, ChordErrorFallsAsTheGridIsRefined) {
  for (const Vec2 ptr : {Vec2{0.08, 0.0}, Vec2{0.0, 0.03}, Vec2{-0.06, 0.01}}) {
    double prev = INFINITY;
    for (int n : {13, 25, 49, 97}) {
      ModelOptions o;
      o.grid = {n, n};
      auto m = make_model(GetParam(), o);
      Pose p;
      m->pose({ptr.x, ptr.y}, p);
      const double e = max_edge_strain(o.sheet, o.grid, p.vertices);
      EXPECT_GT(e, 0.0);
      // Halving h must cut the chord error by about 4 (at least 3).
      if (std::isfinite(prev)) {
        EXPECT_LT(e, prev / 3.0) << GetParam() << " n=" << n;
      }
      prev = e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Geometric, Wrapping, ::testing::Values("cylinder", "cone"));

}  // namespace
}  // namespace pageturn
