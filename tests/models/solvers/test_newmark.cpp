// solvers::NewmarkRule (models/solvers/newmark.hpp): eq. 33's update is exact
// for constant acceleration, the trapezoidal rule keeps a linear oscillator's
// energy, γ > ½ damps it, and the step matrix's coefficients are the
// derivatives of the rates they stand for.
#include "models/solvers/newmark.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pageturn::solvers {
namespace {

using Eigen::Vector3d;

TEST(NewmarkRule, ConstantAccelerationIsIntegratedExactlyForAnyBetaAndGamma) {
  const Vector3d a(0.3, -9.81, 2.0), v(1.0, 0.5, -0.25);
  for (double beta : {0.25, 0.3, 0.5})
    for (double gamma : {0.5, 0.6}) {
      const NewmarkRule rule{0.02, beta, gamma};
      const double dt = rule.dt;
      const Vector3d dx = dt * v + 0.5 * dt * dt * a;  // the exact displacement
      Vector3d v1, a1;
      rule.advance(dx, v, a, v1, a1);
      EXPECT_LT((a1 - a).norm(), 1e-10 * a.norm()) << beta << ' ' << gamma;
      EXPECT_LT((v1 - (v + dt * a)).norm(), 1e-12) << beta << ' ' << gamma;
    }
}

/// One step of x'' = −ω² x under the rule: the implicit equation
/// a' = −ω² x' with a' = offset(x' − x, v, a)/(β Δh²), solved for x'.
void oscillator_step(const NewmarkRule& r, double omega, Vector3d& x, Vector3d& v, Vector3d& a) {
  const double b = r.beta * r.dt * r.dt;
  const Vector3d known = x + r.dt * v + r.dt * r.dt * (0.5 - r.beta) * a;
  const Vector3d x1 = known / (1 + b * omega * omega);
  Vector3d v1, a1;
  r.advance(x1 - x, v, a, v1, a1);
  x = x1;
  v = v1;
  a = a1;
}

TEST(NewmarkRule, TheTrapezoidalRuleKeepsAnOscillatorsEnergyAndGammaAboveAHalfDampsIt) {
  const double omega = 50;  // ω Δh = 1: far beyond an explicit rule's stability limit
  auto energy = [&](const Vector3d& x, const Vector3d& v) {
    return 0.5 * v.squaredNorm() + 0.5 * omega * omega * x.squaredNorm();
  };
  for (double gamma : {0.5, 0.6}) {
    const NewmarkRule rule{0.02, 0.25 * (gamma + 0.5) * (gamma + 0.5), gamma};
    Vector3d x(0.01, 0, 0.005), v(0, 0.2, 0), a = -omega * omega * x;
    const double e0 = energy(x, v);
    for (int n = 0; n < 1000; ++n) oscillator_step(rule, omega, x, v, a);
    const double e1 = energy(x, v);
    if (gamma == 0.5) {
      EXPECT_NEAR(e1 / e0, 1.0, 1e-10);
    } else {
      EXPECT_LT(e1, 0.5 * e0);  // numerical damping of the high frequency
      EXPECT_GT(e1, 0.0);
    }
  }
}

TEST(NewmarkRule, StepMatrixCoefficientsAreTheDerivativesOfTheRates) {
  const NewmarkRule rule{0.01, 0.3, 0.6, 2.5};
  const Vector3d v(0.1, 0.2, -0.3), a(1, -2, 0.5), dx(1e-3, 2e-3, -1e-3);
  Vector3d v0, a0, v1, a1;
  rule.advance(dx, v, a, v0, a0);
  const double h = 1e-7;
  rule.advance(dx + Vector3d(h, 0, 0), v, a, v1, a1);
  const double da = (a1.x() - a0.x()) / h, dv = (v1.x() - v0.x()) / h;
  EXPECT_NEAR(da, rule.acceleration_coef(), 1e-6 * rule.acceleration_coef());
  EXPECT_NEAR(dv, rule.velocity_coef(), 1e-6 * rule.velocity_coef());
  // The inertia + damping force per unit mass, a' + c v', has slope stiffness().
  EXPECT_NEAR(da + rule.c * dv, rule.stiffness(), 1e-6 * rule.stiffness());
}

}  // namespace
}  // namespace pageturn::solvers
