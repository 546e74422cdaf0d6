// fem-shell against published references: the small-deflection cantilever
// (P L³ / 3EI), the end-shear cantilever of Sze, Liu & Lo (2004), and the heavy
// elastica (models/solvers/elastica.hpp) as a page clamped at the spine; convergence
// under mesh refinement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "models/shell/fem_shell.hpp"
#include "models/shell/shell_solver.hpp"
#include "models/solvers/elastica.hpp"
#include "tests/models/sze2004.hpp"

namespace pageturn {
using namespace pageturn::shell;
using namespace pageturn::solvers;
namespace {

using shell::ShellProblem;
using shell::ShellSolver;
using shell::SolveSettings;

/// Sze et al. 2004, section 3.1: L = 10, b = 1, t = 0.1, E = 1.2e6, ν = 0 (EI = 100),
/// clamped at x = 0, no gravity.
ShellProblem sze_strip(int ex, int ey) {
  ShellProblem p;
  p.length = 10;
  p.width = 1;
  p.elements_x = ex;
  p.elements_y = ey;
  p.material = {1.2e6, 0.0, 0.1, 5.0 / 6.0};
  p.areal_density = 0;
  p.gravity = 0;
  p.clamped = true;
  p.stack = false;
  return p;
}

/// A vertical end-shear force P spread over the tip edge consistently with the
/// quadratic edge (1/6, 4/6, 1/6 per element edge).
void load_tip(ShellSolver& s, double P) {
  const auto& m = s.mesh();
  const int I = 2 * m.elements_x(), ey = m.elements_y();
  std::vector<double> share(2 * ey + 1, 0.0);
  for (int f = 0; f < ey; ++f) {
    share[2 * f] += 1.0 / 6 / ey;
    share[2 * f + 1] += 4.0 / 6 / ey;
    share[2 * f + 2] += 1.0 / 6 / ey;
  }
  for (int J = 0; J <= 2 * ey; ++J)
    s.set_point_force(m.node_at(I, J), Eigen::Vector3d(0, 0, -P * share[J]));
}

/// Tip displacement (inward u, downward w) averaged over the tip edge nodes.
std::pair<double, double> tip(const ShellSolver& s) {
  const auto& m = s.mesh();
  const int I = 2 * m.elements_x();
  double u = 0, w = 0;
  int n = 0;
  for (int J = 0; J <= 2 * m.elements_y(); ++J) {
    const auto& x = s.positions()[m.node_at(I, J)];
    u += m.length() - x.x();
    w += -x.z();
    ++n;
  }
  return {u / n, w / n};
}

SolveSettings tight() {
  SolveSettings st;
  st.force_tolerance = 1e-9;
  st.max_iterations = 300;
  return st;
}

TEST(FemReferences, SmallDeflectionCantileverTipIsPL3Over3EI) {
  for (int ex : {4, 8, 16}) {
    ShellSolver s(sze_strip(ex, 1));
    const double P = 1e-3;  // α = P L²/EI = 1e-3: linear regime
    load_tip(s, P);
    const auto r = s.solve_static(tight());
    ASSERT_TRUE(r.converged) << r.message;
    const double exact = P * 1000.0 / (3 * 100.0);  // P L³ / 3EI
    EXPECT_NEAR(tip(s).second, exact, 2e-3 * exact) << ex << " elements";
    std::printf("cantilever P L^3/3EI, %d x 1 elements: tip %.6g vs %.6g (%.3f %%)\n", ex,
                tip(s).second, exact, 100 * (tip(s).second / exact - 1));
  }
}

TEST(FemReferences, SzeLiuLoEndShearCantileverEveryRowWithinTwoPercent) {
  const auto rows = reference::read_sze2004();
  ASSERT_EQ(rows.size(), 20u) << "the reference table " << reference::sze2004_path()
                              << " is missing or incomplete";
  ShellSolver s(sze_strip(16, 1));  // the reference's 16 × 1 mesh
  double worst = 0;
  for (const auto& row : rows) {
    load_tip(s, row.load_ratio * reference::kSzeMaxLoad);  // a dead (fixed-direction) load
    const auto r = s.solve_static(tight());                // warm start from the previous load
    ASSERT_TRUE(r.converged) << r.message << " at P/Pmax " << row.load_ratio;
    const auto [u, w] = tip(s);
    EXPECT_NEAR(u, row.u, 0.02 * row.u) << "u at P/Pmax " << row.load_ratio;
    EXPECT_NEAR(w, row.w, 0.02 * row.w) << "w at P/Pmax " << row.load_ratio;
    worst = std::max({worst, std::abs(u / row.u - 1), std::abs(w / row.w - 1)});
  }
  std::printf("Sze 2004 end shear, 16x1 elements: largest deviation %.2f %% over 20 rows\n",
              100 * worst);
}

/// The page as a cantilever: --free --spine clamped --support none.
ModelOptions cantilever(int nx, int ny, const std::string& solver = "fast") {
  ModelOptions o;
  o.sheet = {0.15, 0.22};
  o.grid = {nx, ny};
  o.paper = "office80";
  o.spine = Spine::clamped;
  o.support = Support::none;
  o.solver = solver;
  return o;
}

/// Largest distance (m) of the pose's vertices from the heavy elastica at the same
/// arc length (the rest x of the vertex; the sheet is inextensible to 1e-6).
double elastica_error(const ModelOptions& o, const Pose& pose) {
  const PaperStock& stock = paper_stock(o.paper);
  const double g = 9.81;
  const ElasticaShape ref =
      heavy_cantilever(o.sheet.width, stock.bending_stiffness() * o.sheet.height,
                       stock.grammage * g * o.sheet.height);
  double worst = 0;
  for (int j = 0; j < o.grid.ny; ++j)
    for (int i = 0; i < o.grid.nx; ++i) {
      const Vec3& v = pose.vertices[static_cast<std::size_t>(j) * o.grid.nx + i];
      const double s = o.sheet.width * i / (o.grid.nx - 1);
      worst = std::max(worst, std::hypot(v.x - ref.x_at(s), v.z - ref.z_at(s)));
    }
  return worst;
}

TEST(FemReferences, HeavyElasticaWithinOnePercentOfPageWidth) {
  const ModelOptions o = cantilever(11, 11);
  auto model = make_model("fem-shell", o);
  Pose pose;
  model->pose_free(pose);
  ASSERT_TRUE(finite(pose));
  const double err = elastica_error(o, pose);
  const double tip_sag = -pose.vertices[10].z;
  EXPECT_GT(tip_sag, 0.3 * o.sheet.width);  // a large deflection (κ = qL³/B ≈ 8)
  EXPECT_LT(err, 0.01 * o.sheet.width);
  std::printf(
      "heavy elastica, office80 page 0.15 x 0.22 m, 11x11 grid: tip sag %.4f m, "
      "largest deviation %.3f %% of the width\n",
      tip_sag, 100 * err / o.sheet.width);
}

TEST(FemReferences, ConvergesUnderMeshRefinement) {
  std::vector<double> errors;
  for (int nx : {3, 5, 9, 17}) {
    const ModelOptions o = cantilever(nx, 5);
    auto model = make_model("fem-shell", o);
    Pose pose;
    model->pose_free(pose);
    errors.push_back(elastica_error(o, pose));
    std::printf("heavy elastica, %d x 5 grid (%d elements along x): deviation %.4f %% of W\n", nx,
                nx / 2, 100 * errors.back() / o.sheet.width);
  }
  for (std::size_t k = 1; k < errors.size(); ++k) EXPECT_LT(errors[k], errors[k - 1]);
  // What is left at the finest mesh is the plate-versus-beam difference (ν ≠ 0).
  EXPECT_LT(errors.back(), 0.01 * 0.15);
}

TEST(FemReferences, SurveyNewmarkReachesTheStaticEquilibrium) {
  // Both to the same tolerance: residual ≤ 1e-5 of a node's weight (and, for
  // Newmark, every node slower than 1e-5 m/s).
  Pose fast, survey;
  ModelOptions of = cantilever(7, 5, "fast"), os = cantilever(7, 5, "survey");
  of.tolerance = os.tolerance = 1e-5;
  make_model("fem-shell", of)->pose_free(fast);
  make_model("fem-shell", os)->pose_free(survey);
  ASSERT_EQ(fast.vertices.size(), survey.vertices.size());
  double diff = 0;
  for (std::size_t k = 0; k < fast.vertices.size(); ++k)
    diff = std::max(diff, norm(fast.vertices[k] - survey.vertices[k]));
  EXPECT_GT(survey.iterations, 10);  // it integrated in time
  EXPECT_LT(diff, 1e-4 * 0.15);
  std::printf("fast: %d Newton iterations; survey: %d Newmark steps; poses differ by %.2e m\n",
              fast.iterations, survey.iterations, diff);
}

}  // namespace
}  // namespace pageturn
