// Finite-difference checks of every spring-model kernel: spring laws, triangle area
// energy, dihedral hinge energy, and the assembled system of each model, on random
// and degenerate configurations. Each check counts the entries it compared and
// requires a non-zero derivative, so it cannot pass empty.
#include <gtest/gtest.h>
#include <array>

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Dense>

#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "models/springs/dihedral_kernels.hpp"
#include "models/springs/kernels.hpp"
#include "models/springs/spring_model.hpp"

namespace pageturn {
using namespace pageturn::springs;
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

/// Compares an analytic gradient with central differences of f; returns the
/// number of entries compared. Tolerance relative to the gradient's size.
int check_gradient(const std::function<double(const VectorXd&)>& f, const VectorXd& x,
                   const VectorXd& g, double h, double rtol) {
  const double scale = std::max(g.lpNorm<Eigen::Infinity>(), 1e-300);
  int n = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (f(xp) - f(xm)) / (2 * h);
    EXPECT_NEAR(g(i), fd, rtol * scale) << "entry " << i;
    ++n;
  }
  return n;
}

/// Compares an analytic Hessian with central differences of the gradient.
int check_hessian(const std::function<VectorXd(const VectorXd&)>& grad, const VectorXd& x,
                  const Eigen::MatrixXd& hess, double h, double rtol) {
  const double scale = std::max(hess.lpNorm<Eigen::Infinity>(), 1e-300);
  int n = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const VectorXd col = (grad(xp) - grad(xm)) / (2 * h);
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      EXPECT_NEAR(hess(k, i), col(k), rtol * scale) << "entry " << k << "," << i;
      ++n;
    }
  }
  return n;
}

enum class Law { hooke, tension, arc };

SpringScalar eval_law(Law law, double l, double rest) {
  switch (law) {
    case Law::hooke: return hooke(l, rest, 3.0);
    case Law::tension: return tension_only(l, rest, 3.0);
    case Law::arc: return arc_bend(l, rest, 0.7, bend_quartic());
  }
  return {};
}

double spring_energy(Law law, const VectorXd& x, double rest) {
  return eval_law(law, (x.segment<3>(3) - x.segment<3>(0)).norm(), rest).energy;
}

VectorXd spring_gradient(Law law, const VectorXd& x, double rest) {
  const Vector3d a = x.segment<3>(0), b = x.segment<3>(3);
  Vector3d gb;
  spring_derivatives(a, b, rest, eval_law(law, (b - a).norm(), rest), &gb, nullptr);
  VectorXd g(6);
  g << -gb, gb;
  return g;
}

Eigen::MatrixXd spring_hessian(Law law, const VectorXd& x, double rest) {
  const Vector3d a = x.segment<3>(0), b = x.segment<3>(3);
  Eigen::Matrix3d k;
  spring_derivatives(a, b, rest, eval_law(law, (b - a).norm(), rest), nullptr, &k);
  Eigen::MatrixXd h(6, 6);
  h << k, -k, -k, k;
  return h;
}

TEST(SpringKernels, EveryLawMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int compared = 0;
  for (Law law : {Law::hooke, Law::tension, Law::arc}) {
    // Random directions; lengths in the law's active range (stretched for
    // tension, compressed by 1 … 60% for the arc law, both ways for Hooke).
    for (double ratio : {0.4, 0.8, 0.95, 1.05, 1.3}) {
      if (law == Law::tension && ratio < 1) continue;
      if (law == Law::arc && ratio > 1) continue;
      for (int trial = 0; trial < 3; ++trial) {
        Vector3d dir(u(rng), u(rng), u(rng));
        dir.normalize();
        const double rest = 0.02;
        VectorXd x(6);
        x << u(rng), u(rng), u(rng), 0, 0, 0;
        x.segment<3>(3) = x.segment<3>(0) + ratio * rest * dir;
        const VectorXd g = spring_gradient(law, x, rest);
        ASSERT_GT(g.norm(), 0.0);
        compared += check_gradient([&](const VectorXd& y) { return spring_energy(law, y, rest); },
                                   x, g, 1e-7 * rest, 1e-5);
        const Eigen::MatrixXd h = spring_hessian(law, x, rest);
        ASSERT_GT(h.norm(), 0.0);
        compared += check_hessian([&](const VectorXd& y) { return spring_gradient(law, y, rest); },
                                  x, h, 1e-7 * rest, 1e-5);
      }
    }
  }
  EXPECT_EQ(compared, (6 + 36) * 3 * (5 + 2 + 3));
}

TEST(SpringKernels, DegenerateSpringStaysFinite) {
  Vector3d gb;
  Eigen::Matrix3d k;
  spring_derivatives(Vector3d(1, 2, 3), Vector3d(1, 2, 3), 0.01, hooke(0.0, 0.01, 5.0), &gb, &k);
  EXPECT_TRUE(gb.allFinite());
  EXPECT_TRUE(k.allFinite());
  EXPECT_GT(gb.norm(), 0.0);  // a collapsed Hooke spring still pushes apart
}

TEST(SpringKernels, BendQuarticFitsTheArcLaw) {
  const BendQuartic& q = bend_quartic();
  EXPECT_NEAR(q.value(1.0), 12.0, 1e-12);  // onset of buckling, held exactly
  double worst = 0;
  for (int k = 0; k <= 200; ++k) {
    const double s = k / 200.0;
    worst = std::max(worst, std::abs(q.value(s) - arc_bend_force(s)) / arc_bend_force(s));
  }
  EXPECT_LT(worst, 0.04);
  // The survey's sign pattern −a4 s⁴ + a3 s³ − a2 s² + a1 s − a0 with positive a's
  // holds for −f_b (the survey's l points the other way, see the header).
  EXPECT_GT(q.c4, 0);
  EXPECT_LT(q.c3, 0);
  EXPECT_GT(q.c2, 0);
  EXPECT_LT(q.c1, 0);
  EXPECT_GT(q.c0, 0);
  // The arc law is the derivative of the arc's bending energy ½ θ²/L (B = L = 1):
  // f = −dE/dd. Check at s = 0.7 by differentiating E(θ) numerically.
  auto chord = [](double th) { return std::sin(th / 2) / (th / 2); };
  double lo = 1e-6, hi = 6.2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (chord(mid) > 0.7 ? lo : hi) = mid;
  }
  const double th = 0.5 * (lo + hi), dth = 1e-6;
  const double dE = 0.5 * ((th + dth) * (th + dth) - (th - dth) * (th - dth));
  const double dd = chord(th + dth) - chord(th - dth);
  EXPECT_NEAR(arc_bend_force(0.7), -dE / dd, 1e-5 * arc_bend_force(0.7));
}

VectorXd stack(std::initializer_list<Vector3d> vs) {
  VectorXd x(3 * vs.size());
  int i = 0;
  for (const auto& v : vs) x.segment<3>(3 * i++) = v;
  return x;
}

TEST(DihedralKernels, AreaEnergyMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int compared = 0;
  std::vector<VectorXd> cases;
  for (int t = 0; t < 4; ++t)
    cases.push_back(stack({Vector3d(u(rng), u(rng), u(rng)), Vector3d(u(rng), u(rng), u(rng)),
                           Vector3d(u(rng), u(rng), u(rng))}));
  cases.push_back(stack({Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)}));  // flat
  cases.push_back(
      stack({Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0.5, 1e-3, 1e-4)}));  // sliver
  for (const VectorXd& x : cases) {
    auto e = [](const VectorXd& y) {
      double en = 0;
      area_energy(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6), 0.3, 2.0, &en, nullptr,
                  nullptr);
      return en;
    };
    auto g = [](const VectorXd& y) {
      Vec9 gr;
      area_energy(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6), 0.3, 2.0, nullptr, &gr,
                  nullptr);
      return VectorXd(gr);
    };
    Mat9 h;
    area_energy(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), 0.3, 2.0, nullptr, nullptr, &h);
    const double step =
        1e-7 * std::max(1e-3, 2 * triangle_area(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6)));
    ASSERT_GT(g(x).norm(), 0.0);
    ASSERT_GT(h.norm(), 0.0);
    compared += check_gradient(e, x, g(x), step, 1e-5);
    compared += check_hessian(g, x, Eigen::MatrixXd(h), step, 1e-4);
  }
  EXPECT_EQ(compared, 6 * (9 + 81));
}

TEST(DihedralKernels, HingeEnergyMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<VectorXd> cases;
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0.4, 1, 0), d(0.6, -1, 0);
  for (int t = 0; t < 4; ++t) {  // random bends
    VectorXd x = stack({a, b, c, d});
    for (int i = 0; i < 12; ++i) x(i) += 0.3 * u(rng);
    cases.push_back(x);
  }
  cases.push_back(stack({a, b, c, d}));                          // flat
  cases.push_back(stack({a, b, c, Vector3d(0.6, 0.95, 0.3)}));   // folded over, θ ≈ ±150°
  cases.push_back(stack({a, b, Vector3d(0.4, 2e-3, 1e-3), d}));  // near-zero-area T1
  int compared = 0;
  for (const VectorXd& x : cases) {
    for (double rest : {0.0, 0.2}) {
      auto e = [rest](const VectorXd& y) {
        double en = 0;
        hinge_energy(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6), y.segment<3>(9), rest, 0.5,
                     &en, nullptr, nullptr);
        return en;
      };
      auto g = [rest](const VectorXd& y) {
        Vec12 gr;
        hinge_energy(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6), y.segment<3>(9), rest, 0.5,
                     nullptr, &gr, nullptr);
        return VectorXd(gr);
      };
      Mat12 h;
      hinge_energy(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9), rest, 0.5,
                   nullptr, nullptr, &h);
      ASSERT_GT(h.norm(), 0.0);
      if (rest != 0.0 || dihedral_angle(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6),
                                        x.segment<3>(9)) != 0.0) {
        ASSERT_GT(g(x).norm(), 0.0);
      }
      compared += check_gradient(e, x, g(x), 1e-7, 1e-5);
      compared += check_hessian(g, x, Eigen::MatrixXd(h), 1e-7, 2e-4);
      // and the angle's own gradient
      const Vec12 gt = dihedral_angle_gradient(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6),
                                               x.segment<3>(9));
      compared += check_gradient(
          [](const VectorXd& y) {
            return dihedral_angle(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6),
                                  y.segment<3>(9));
          },
          x, VectorXd(gt), 1e-7, 1e-5);
    }
  }
  EXPECT_EQ(compared, 7 * 2 * (12 + 144 + 12));
}

TEST(DihedralKernels, ClosedFormHessiansMatchTheForwardModeDerivative) {
  // The closed-form Hessians against the forward-mode derivative of the
  // closed-form gradients (exact to rounding, not to a finite difference's
  // truncation): random, flat, folded-over and nearly degenerate triangles
  // and hinges, at and away from their rest states.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rnd = [&] { return Vector3d(u(rng), u(rng), u(rng)); };
  int compared = 0;
  std::vector<std::array<Vector3d, 3>> tris = {
      {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)},
      {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0.5, 1e-3, 1e-4)}};
  for (int t = 0; t < 20; ++t) tris.push_back({rnd(), rnd(), rnd()});
  for (const auto& tr : tris)
    for (double rest : {0.05, 0.3, 2.0}) {
      Mat9 closed, forward;
      area_energy(tr[0], tr[1], tr[2], rest, 2.0, nullptr, nullptr, &closed);
      area_hessian_forward_mode(tr[0], tr[1], tr[2], rest, 2.0, &forward);
      ASSERT_GT(forward.norm(), 0.0);
      EXPECT_LE((closed - forward).norm(), 1e-10 * forward.norm());
      ++compared;
    }
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0.4, 1, 0), d(0.6, -1, 0);
  std::vector<std::array<Vector3d, 4>> hinges = {
      {a, b, c, d}, {a, b, c, Vector3d(0.6, 0.95, 0.3)}, {a, b, Vector3d(0.4, 2e-3, 1e-3), d}};
  for (int t = 0; t < 20; ++t)
    hinges.push_back({a + 0.3 * rnd(), b + 0.3 * rnd(), c + 0.3 * rnd(), d + 0.3 * rnd()});
  for (int t = 0; t < 5; ++t) hinges.push_back({rnd(), rnd(), rnd(), rnd()});
  for (const auto& h : hinges)
    for (double rest : {0.0, 0.2, -2.5}) {
      Mat12 closed, forward;
      hinge_energy(h[0], h[1], h[2], h[3], rest, 0.5, nullptr, nullptr, &closed);
      hinge_hessian_forward_mode(h[0], h[1], h[2], h[3], rest, 0.5, &forward);
      ASSERT_GT(forward.norm(), 0.0);
      EXPECT_LE((closed - forward).norm(), 1e-9 * forward.norm());
      ++compared;
    }
  EXPECT_EQ(compared, 3 * 22 + 3 * 28);
}

TEST(DihedralKernels, FlatHingeHasZeroAngleAndFoldedHasPi) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0.5, 1, 0), d(0.5, -1, 0);
  EXPECT_NEAR(dihedral_angle(a, b, c, d), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(dihedral_angle(a, b, c, Vector3d(0.5, 1, 1e-9))), 3.14159265, 1e-6);
  EXPECT_LT(dihedral_angle(a, b, c, Vector3d(0.5, -1, 0.5)), 0.0);
}

/// Central-difference check of a system's gradient and exact Hessian on its
/// free dofs at @p x; returns the number of dofs checked.
int check_system(const SpringSystem& sys, const VectorXd& x, double step = 1e-8) {
  VectorXd g;
  sys.gradient(x, g);
  VectorXd gr;
  sys.gather(g, gr);
  EXPECT_GT(gr.norm(), 0.0);
  const auto& fv = sys.free_vertices();
  const double gmax = gr.lpNorm<Eigen::Infinity>();
  SpringSystem copy = sys;
  copy.assemble(x, 0, 0, 1);
  const Eigen::MatrixXd h(copy.matrix());
  EXPECT_GT(h.norm(), 0.0);
  const double hmax = h.lpNorm<Eigen::Infinity>();
  int compared = 0;
  for (std::size_t f = 0; f < fv.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index i = 3 * fv[f] + c;
      VectorXd xp = x, xm = x;
      xp(i) += step;
      xm(i) -= step;
      EXPECT_NEAR(gr(3 * f + c), (sys.energy(xp) - sys.energy(xm)) / (2 * step), 1e-5 * gmax)
          << "dof " << 3 * f + c;
      VectorXd gp, gm, gpr, gmr;
      sys.gradient(xp, gp);
      sys.gradient(xm, gm);
      sys.gather(gp, gpr);
      sys.gather(gm, gmr);
      const VectorXd col = (gpr - gmr) / (2 * step);
      for (Eigen::Index k = 0; k < col.size(); ++k)
        EXPECT_NEAR(h(k, 3 * f + c), col(k), 1e-5 * hmax) << "entry " << k << "," << 3 * f + c;
      ++compared;
    }
  return compared;
}

/// "model" or "model/survey" (the survey integrator's sheet: for spring-bend
/// the elements differ, see models/springs/bend.hpp).
std::unique_ptr<PageModel> model_of(const std::string& param, ModelOptions o) {
  const auto slash = param.find('/');
  if (slash != std::string::npos) o.solver = param.substr(slash + 1);
  return make_model(param.substr(0, slash), o);
}

/// The assembled energy, gradient and Hessian of each model's whole sheet.
class SpringSystemFd : public ::testing::TestWithParam<std::string> {};

TEST_P(SpringSystemFd, GradientAndHessianMatchFiniteDifferences) {
  ModelOptions o;
  o.sheet = {0.05, 0.06};
  o.grid = {4, 5};
  o.spine = Spine::clamped;
  o.support = Support::stack;
  auto model = model_of(GetParam(), o);
  auto* m = dynamic_cast<SpringModel*>(model.get());
  ASSERT_NE(m, nullptr);
  const SpringSystem& sys = m->system(false);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.002);
  for (int trial = 0; trial < 3; ++trial) {
    // The third trial with an edge load (SpringModel::set_edge_load) on top.
    if (trial == 2) m->set_edge_load(0.01);
    VectorXd x = m->positions();
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if (!sys.is_fixed(static_cast<int>(i / 3))) x(i) += n(rng);
    EXPECT_EQ(check_system(sys, x), sys.free_dofs());
  }
  // The load is in the energy: its gradient on the free edge's z is larger.
  VectorXd g_loaded, g_plain;
  sys.gradient(m->positions(), g_loaded);
  m->set_edge_load(0);
  sys.gradient(m->positions(), g_plain);
  const int edge_vertex = o.grid.nx * 2 + o.grid.nx - 1;  // row 2 of 5, last column
  EXPECT_NEAR(g_loaded(3 * edge_vertex + 2) - g_plain(3 * edge_vertex + 2), 0.01 / (o.grid.ny - 1),
              1e-12);
}

// Every sheet on the configurations where a kink or a degenerate element would
// show: flat, folded over by ~170° along a column, and with one cell collapsed
// to a near-zero area.
TEST_P(SpringSystemFd, MatchAtFlatFoldedAndDegenerate) {
  ModelOptions o;
  o.sheet = {0.05, 0.06};
  o.grid = {5, 5};
  o.spine = Spine::clamped;
  o.support = Support::none;
  auto model = model_of(GetParam(), o);
  auto* m = dynamic_cast<SpringModel*>(model.get());
  ASSERT_NE(m, nullptr);
  const SpringSystem& sys = m->system(false);
  const VectorXd flat = m->positions();
  VectorXd folded = flat;
  // Columns i ≥ 2 (x ≥ 0.025) folded back over the sheet about the line x = 0.025.
  const double xf = 0.025, angle = 170.0 * 3.14159265358979 / 180.0;
  for (int v = 0; v < 25; ++v) {
    const double dx = flat(3 * v) - xf;
    if (dx <= 1e-12) continue;
    folded(3 * v) = xf + dx * std::cos(angle);
    folded(3 * v + 2) = dx * std::sin(angle);
  }
  VectorXd degenerate = flat;
  // Vertex (2, 2) moved to within 1e-4 of an edge length of (2, 1): a
  // near-zero-length edge between two near-zero-area cells.
  degenerate.segment<3>(3 * 12) =
      flat.segment<3>(3 * 7) + 1e-4 * (flat.segment<3>(3 * 12) - flat.segment<3>(3 * 7));
  degenerate(3 * 12 + 2) += 1e-6;
  int checked = 0;
  for (VectorXd x : {flat, folded, degenerate}) {
    // Stretched by 1e-6 in the plane, so that spring-bend's one-sided springs
    // are off their kinks at the rest length (the tension-only springs' C¹ one
    // for both solvers, the survey's bend springs' C⁰ one; there no difference
    // quotient holds); still flat and folded.
    for (int v : sys.free_vertices()) x.segment<2>(3 * v) *= 1 + 1e-6;
    checked += check_system(sys, x, 1e-9);
  }
  EXPECT_EQ(checked, 3 * sys.free_dofs());
}

INSTANTIATE_TEST_SUITE_P(Models, SpringSystemFd,
                         ::testing::Values("spring-basic", "spring-bend", "spring-bend/survey",
                                           "spring-dihedral"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (ch == '-' || ch == '/') ch = '_';
                           return s;
                         });

}  // namespace
}  // namespace pageturn
