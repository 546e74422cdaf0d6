// Solving a mass-spring model on a physics grid and resampling its poses onto
// the output grid (models/core/resample.hpp): the interpolation's exactness and
// order of accuracy, and the resampled model's boundary conditions, support,
// mirroring, cache identity and agreement with the heavy elastica.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "models/core/error.hpp"
#include "models/core/mesh.hpp"
#include "models/core/model.hpp"
#include "models/core/resample.hpp"
#include "models/registry.hpp"
#include "models/solvers/elastica.hpp"
#include "models/springs/spring_model.hpp"

namespace pageturn {
using namespace pageturn::springs;
using namespace pageturn::solvers;
namespace {

using Surface = std::function<Vec3(double u, double v)>;

std::vector<Vec3> sample(const Grid& g, const Surface& f) {
  std::vector<Vec3> out;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) out.push_back(f(double(i) / (g.nx - 1), double(j) / (g.ny - 1)));
  return out;
}

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

/// Largest distance between the resampled @p from-grid samples of @p f and f
/// itself at the @p to-grid's vertices; @p interior: only vertices of the
/// output at least one physics spacing from the border (both directions).
double resample_error(const Grid& from, const Grid& to, const Surface& f, bool interior = false) {
  GridResampler r(from, to);
  std::vector<Vec3> out;
  r.resample(sample(from, f), out);
  const auto exact = sample(to, f);
  double worst = 0;
  for (int j = 0; j < to.ny; ++j) {
    for (int i = 0; i < to.nx; ++i) {
      const double u = double(i) / (to.nx - 1), v = double(j) / (to.ny - 1);
      const double hu = 1.0 / (from.nx - 1), hv = 1.0 / (from.ny - 1);
      if (interior && (u < hu || u > 1 - hu || v < hv || v > 1 - hv)) continue;
      worst = std::max(worst, distance(out[j * to.nx + i], exact[j * to.nx + i]));
    }
  }
  return worst;
}

// A page wrapped round a cylinder of radius R along x, twisted a little in y:
// smooth, curved in both directions, not a polynomial.
Vec3 wrapped(double u, double v) {
  const double r = 0.05, w = 0.15, h = 0.22;
  const double s = u * w;
  return {r * std::sin(s / r), h * v, r * (1 - std::cos(s / r)) + 0.01 * std::sin(3 * v) * u};
}

TEST(GridResampler, PassesThroughEveryPhysicsVertex) {
  // 9×13 onto 17×25: every other output vertex is a physics vertex.
  const Grid from{9, 13}, to{17, 25};
  const auto in = sample(from, wrapped);
  std::vector<Vec3> out;
  GridResampler(from, to).resample(in, out);
  ASSERT_EQ(out.size(), std::size_t(to.vertex_count()));
  int checked = 0;
  for (int j = 0; j < from.ny; ++j) {
    for (int i = 0; i < from.nx; ++i) {
      const Vec3& a = out[(2 * j) * to.nx + 2 * i];
      const Vec3& b = in[j * from.nx + i];
      EXPECT_EQ(a.x, b.x);
      EXPECT_EQ(a.y, b.y);
      EXPECT_EQ(a.z, b.z);
      ++checked;
    }
  }
  EXPECT_EQ(checked, from.vertex_count());
  // And onto its own grid it is the identity.
  GridResampler(from, from).resample(in, out);
  for (std::size_t k = 0; k < in.size(); ++k) EXPECT_EQ(distance(out[k], in[k]), 0.0);
}

TEST(GridResampler, ReproducesQuadraticSurfacesAndNoMore) {
  const Grid from{7, 5}, to{40, 31};
  const Surface quadratic = [](double u, double v) {
    return Vec3{u * u - 0.5 * u * v + 0.2, v * v + u, 0.3 * u * u + 0.7 * v * v - u * v};
  };
  EXPECT_LT(resample_error(from, to, quadratic), 1e-14);
  // A cubic is not reproduced: a guard that the check above is not vacuous.
  const Surface cubic = [](double u, double v) { return Vec3{u * u * u, v, u * v * v}; };
  EXPECT_GT(resample_error(from, to, cubic), 1e-4);
  // A 2-vertex line is linear interpolation: exact for linear surfaces.
  const Surface linear = [](double u, double v) {
    return Vec3{0.3 * u - 0.1 * v + 0.2, 2 * v, u + v};
  };
  EXPECT_LT(resample_error(Grid{2, 2}, to, linear), 1e-14);
}

TEST(GridResampler, ConvergesAtThirdOrder) {
  // Physics grids 9, 17, 33, 65 along each side (h halves), output 129×129.
  const Grid to{129, 129};
  std::vector<double> err;
  for (int n : {9, 17, 33, 65}) err.push_back(resample_error(Grid{n, n}, to, wrapped));
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double order = std::log2(err[k - 1] / err[k]);
    EXPECT_GT(order, 2.7) << "h/" << (1 << k) << ": " << err[k - 1] << " -> " << err[k];
  }
  std::printf("largest error of 9, 17, 33, 65 on 129 along each side: %.3g %.3g %.3g %.3g m\n",
              err[0], err[1], err[2], err[3]);
}

ModelOptions resampled(Grid out, Grid physics) {
  ModelOptions o;
  o.grid = out;
  o.physics_grid = physics;
  return o;
}

TEST(ResampledModel, MadeOnlyForTheMassSpringModelsAndOnlyWhenTheGridsDiffer) {
  auto m = make_model("spring-dihedral", resampled({33, 47}, {17, 24}));
  auto* r = dynamic_cast<ResampledModel*>(m.get());
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->name(), "spring-dihedral");
  EXPECT_EQ(r->grid().nx, 33);
  EXPECT_EQ(r->inner().grid().nx, 17);
  EXPECT_EQ(r->inner().grid().ny, 24);
  // The solver names the physics grid, so that a turn cache made this way is
  // never taken for the model solved on the output grid.
  EXPECT_EQ(r->solver(), "newton@17x24");
  EXPECT_EQ(r->tolerance(), r->inner().tolerance());
  // Equal grids: the model itself.
  auto same = make_model("spring-bend", resampled({16, 24}, {16, 24}));
  EXPECT_EQ(dynamic_cast<ResampledModel*>(same.get()), nullptr);
  EXPECT_NE(dynamic_cast<SpringModel*>(same.get()), nullptr);
  // Other models, and physics grids outside the grid limits, are refused.
  for (const char* other : {"cone", "peel2d", "fem-shell"})
    EXPECT_THROW(make_model(other, resampled({16, 24}, {8, 12})), InvalidInput) << other;
  EXPECT_THROW(make_model("spring-basic", resampled({16, 24}, {1, 12})), InvalidInput);
  EXPECT_THROW(make_model("spring-basic", resampled({16, 24}, {8, 300})), InvalidInput);
}

TEST(ResampledModel, PosesAreTheInnerModelsResampledWithTheCornerOnTarget) {
  const Grid physics{9, 13}, out{17, 25};  // every other output vertex is a physics vertex
  auto m = make_model("spring-dihedral", resampled(out, physics));
  auto inner = make_model("spring-dihedral", [&] {
    ModelOptions o;
    o.grid = physics;
    return o;
  }());
  const Sheet& sheet = m->sheet();
  for (const Corner corner : {Corner::bottom, Corner::top}) {
    for (const double x : {0.12, 0.05, -0.08}) {
      const Pointer p{x, corner == Corner::bottom ? 0.02 : sheet.height - 0.02, corner};
      Pose a, b;
      m->pose(p, a);
      inner->pose(p, b);
      ASSERT_EQ(a.grid.nx, out.nx);
      ASSERT_EQ(a.vertices.size(), std::size_t(out.vertex_count()));
      EXPECT_EQ(a.iterations, b.iterations);
      EXPECT_DOUBLE_EQ(a.progress, b.progress);
      EXPECT_EQ(a.target.corner, corner);
      for (int j = 0; j < physics.ny; ++j) {
        for (int i = 0; i < physics.nx; ++i) {
          const Vec3& va = a.vertices[(2 * j) * out.nx + 2 * i];
          const Vec3& vb = b.vertices[j * physics.nx + i];
          // Equal up to the clamp of z at the stack (the penalty lets a vertex
          // sink ~1e-9 m).
          EXPECT_NEAR(distance(va, vb), 0.0, 1e-8) << i << "," << j;
        }
      }
      // The held corner on its target, the spine column on the spine, nothing
      // below the stack.
      const int corner_index = corner == Corner::bottom ? out.nx - 1 : out.vertex_count() - 1;
      EXPECT_LT(distance(a.vertices[corner_index], a.target.book(sheet)), 1e-9);
      for (int j = 0; j < out.ny; ++j) {
        const Vec3& s = a.vertices[j * out.nx];
        EXPECT_NEAR(s.x, 0.0, 1e-12);
        EXPECT_NEAR(s.z, 0.0, 1e-12);
        EXPECT_NEAR(s.y, sheet.height * j / (out.ny - 1), 1e-12);
      }
      for (const auto& v : a.vertices) {
        EXPECT_TRUE(finite(v));
        EXPECT_GE(v.z, 0.0);
      }
    }
  }
}

TEST(ResampledModel, ByDefaultALargeGridIsSolvedWithItsSidesCappedAtThePhysicsSide) {
  // Without --physics-grid a mass-spring model is solved on the output grid
  // with each side capped at kSpringPhysicsSide (26) and resampled.
  const auto inner_grid = [](const char* name, Grid out) {
    ModelOptions o;
    o.grid = out;
    auto m = make_model(name, o);
    auto* r = dynamic_cast<ResampledModel*>(m.get());
    EXPECT_EQ(m->grid().nx, out.nx);
    EXPECT_EQ(m->grid().ny, out.ny);
    return r == nullptr ? Grid{0, 0} : r->inner().grid();
  };
  for (const char* name : {"spring-basic", "spring-bend", "spring-dihedral"}) {
    const int kSpringPhysicsSide = model_info(name).physics_side;
    ASSERT_EQ(kSpringPhysicsSide, 26) << name;
    const Grid big = inner_grid(name, {100, 100});
    EXPECT_EQ(big.nx, kSpringPhysicsSide) << name;
    EXPECT_EQ(big.ny, kSpringPhysicsSide) << name;
    const Grid tall = inner_grid(name, {20, 60});  // only the side over the cap
    EXPECT_EQ(tall.nx, 20) << name;
    EXPECT_EQ(tall.ny, kSpringPhysicsSide) << name;
    EXPECT_EQ(inner_grid(name, {26, 26}).nx, 0) << name;  // at the cap: the model itself
    EXPECT_EQ(inner_grid(name, {16, 24}).nx, 0) << name;
  }
  ModelOptions o;
  o.grid = {100, 100};
  EXPECT_EQ(make_model("spring-dihedral", o)->solver(), "newton@26x26");
  // The other models are solved on the grid asked for.
  for (const char* other : {"cone", "fem-shell"})
    EXPECT_EQ(dynamic_cast<ResampledModel*>(make_model(other, o).get()), nullptr) << other;
  // A physics grid equal to the output grid: the sheet itself, however large.
  o.physics_grid = o.grid;
  auto itself = make_model("spring-dihedral", o);
  EXPECT_EQ(dynamic_cast<ResampledModel*>(itself.get()), nullptr);
  EXPECT_EQ(itself->solver(), "newton");
  // A physics grid over the cap is taken as asked, not capped again.
  o.physics_grid = Grid{34, 34};
  auto m = make_model("spring-bend", o);
  auto* r = dynamic_cast<ResampledModel*>(m.get());
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->inner().grid().nx, 34);
  EXPECT_EQ(dynamic_cast<ResampledModel*>(&r->inner()), nullptr);
  EXPECT_EQ(r->solver(), "newton@34x34");
}

TEST(ResampledModel, CantileverOnTheOutputGridMatchesTheHeavyElastica) {
  // The free cantilever (clamped spine, no support) of a 15 cm page (κ ≈ 8)
  // solved on 26×26 and drawn on 100×100: along the middle row within 1% of
  // the page width of the heavy elastica (the accuracy target is 3%), and no
  // farther from it than the 26×26 pose itself is at its own vertices plus the
  // interpolation's share.
  ModelOptions o = resampled({100, 100}, {26, 26});
  o.sheet = {0.15, 0.22};
  o.spine = Spine::clamped;
  o.support = Support::none;
  auto m = make_model("spring-dihedral", o);
  Pose p;
  m->pose_free(p);
  const PaperStock& s = paper_stock(o.paper);
  const double kappa = s.grammage * 9.81 * std::pow(o.sheet.width, 3) / s.bending_stiffness();
  const auto e = heavy_elastica(kappa);
  const int nx = o.grid.nx;
  double worst = 0, sag = 0;
  for (int j : {49, 50}) {
    for (int i = 0; i < nx; ++i) {
      const double z = p.vertices[j * nx + i].z;
      worst = std::max(worst, std::abs(z - o.sheet.width * e.z_at(double(i) / (nx - 1))));
      sag = std::max(sag, -z);
    }
  }
  EXPECT_GT(sag, 0.05 * o.sheet.width);  // it does sag: a guard for the comparison
  EXPECT_LT(worst / o.sheet.width, 0.01);
}

}  // namespace
}  // namespace pageturn
