// solvers::ChartNewton (models/solvers/chart_newton.hpp) on a unit vector d
// turned by rotations, as the shell's directors are: E(d) = −f·d, whose
// minimum is d = f/|f|. Converges quadratically and keeps d a unit vector,
// takes the system's capped steps, keeps its factor while the residual falls
// fast, reports a tangent no shift makes positive definite, and closes a
// prescribed gap even where the residual is already zero.
#include "models/solvers/chart_newton.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace pageturn::solvers {
namespace {

using Eigen::Vector3d;

/// d on the unit sphere, two chart dofs (rotations about e1, e2 ⊥ d).
class Director final : public ChartedSystem {
 public:
  Director(Vector3d f, Vector3d d) : f_(std::move(f)), d_(d.normalized()) {
    std::vector<Eigen::Triplet<double>> t{{0, 0, 1}, {1, 0, 0}, {1, 1, 1}};
    K_.resize(2, 2);
    K_.setFromTriplets(t.begin(), t.end());
  }
  bool moving() override { return gap_steps > 0; }
  double assemble(bool tangent, bool, Eigen::VectorXd& rhs) override {
    axes();
    // ∂E/∂θ_k = −f·(e_k × d); ∂²E/∂θ_k∂θ_l = (f·d) δ_kl for e_k ⊥ d.
    g_ = Eigen::Vector2d(-f_.dot(e1_.cross(d_)), -f_.dot(e2_.cross(d_)));
    rhs = -g_;
    if (tangent) {
      ++tangents;
      K_.coeffRef(0, 0) = f_.dot(d_);
      K_.coeffRef(1, 1) = f_.dot(d_);
    }
    return -f_.dot(d_);
  }
  double residual(double tol, bool& converged) const override {
    const double r = g_.cwiseAbs().maxCoeff();
    converged = r <= tol;
    return r;
  }
  const Eigen::SparseMatrix<double>& tangent() const override { return K_; }
  std::vector<std::vector<int>> orderings() const override { return {{0, 1}, {1, 0}}; }
  bool take_step(const Eigen::VectorXd& df, std::string& why) override {
    if (!df.allFinite()) {
      why = "non-finite step";
      return false;
    }
    const double m = df.cwiseAbs().maxCoeff();
    const double scale = m > cap ? cap / m : 1.0;
    const Vector3d theta = scale * (df[0] * e1_ + df[1] * e2_);
    largest_turn = std::max(largest_turn, theta.norm());
    if (theta.norm() > 0)
      d_ = (Eigen::AngleAxisd(theta.norm(), theta.normalized()) * d_).normalized();
    if (gap_steps > 0) --gap_steps;
    return true;
  }
  const Vector3d& d() const { return d_; }

  double cap = 10;    ///< largest chart step, rad
  int gap_steps = 0;  ///< iterations a prescribed gap stays open
  int tangents = 0;   ///< assemblies with a tangent
  double largest_turn = 0;

 private:
  void axes() {
    e1_ = (std::abs(d_.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY()).cross(d_).normalized();
    e2_ = d_.cross(e1_);
  }
  Vector3d f_, d_, e1_, e2_;
  Eigen::Vector2d g_;
  Eigen::SparseMatrix<double> K_;
};

TEST(ChartNewton, TurnsAUnitVectorOntoItsEquilibriumAndKeepsItUnit) {
  const Vector3d f(0.0, 1.0, 2.0);
  Director sys(f, Vector3d(1, 0.2, 1));  // about 60° away
  ChartNewton newton;
  IterationReport report;
  ASSERT_TRUE(newton.solve(sys, 1e-12, 30, report)) << report.message;
  EXPECT_LT((sys.d() - f.normalized()).norm(), 1e-11);
  EXPECT_NEAR(sys.d().norm(), 1.0, 1e-15);
  EXPECT_LE(report.iterations, 8);  // quadratic convergence from 60°
  EXPECT_LE(report.residual, 1e-12);
}

TEST(ChartNewton, TakesTheSystemsCappedStepsAndStillArrives) {
  const Vector3d f(0.0, 0.0, 1.0);
  Director free_steps(f, Vector3d(1, 0, 0.8)), capped(f, Vector3d(1, 0, 0.8));
  capped.cap = 0.05;
  ChartNewton a, b;
  IterationReport ra, rb;
  ASSERT_TRUE(a.solve(free_steps, 1e-12, 100, ra)) << ra.message;
  ASSERT_TRUE(b.solve(capped, 1e-12, 100, rb)) << rb.message;
  EXPECT_LE(capped.largest_turn, 0.05 * std::sqrt(2.0) + 1e-15);
  EXPECT_GT(rb.iterations, ra.iterations);
  EXPECT_LT((capped.d() - f).norm(), 1e-11);
}

TEST(ChartNewton, KeepsItsFactorWhileTheResidualFallsFast) {
  Director sys(Vector3d(0.3, -1, 2), Vector3d(0.2, -0.5, 1));
  ChartNewton newton;
  IterationReport report;
  ASSERT_TRUE(newton.solve(sys, 1e-14, 30, report)) << report.message;
  EXPECT_LT(report.factorizations, report.iterations);
  EXPECT_LT(sys.tangents, report.iterations + 1);
}

TEST(ChartNewton, ReportsATangentNoShiftMakesPositiveDefiniteAndTakesNoStep) {
  // More than 90° from the equilibrium f·d < 0: the tangent (f·d) I is negative
  // definite, and a diagonal shift K + μ diag(K) keeps it so.
  const Vector3d start = Vector3d(0.1, 0.0, -1.0).normalized();
  Director sys(Vector3d(0, 0, 1), start);
  ChartNewton newton;
  IterationReport report;
  EXPECT_FALSE(newton.solve(sys, 1e-12, 30, report));
  EXPECT_EQ(report.message, "tangent stiffness could not be made positive definite");
  EXPECT_EQ(report.iterations, 0);
  EXPECT_EQ(sys.d(), start);
}

TEST(ChartNewton, StepsWhileAPrescribedGapIsOpenEvenAtZeroResidual) {
  const Vector3d f(0, 0, 1);
  Director sys(f, f);  // already at equilibrium
  sys.gap_steps = 3;
  ChartNewton newton;
  IterationReport report;
  ASSERT_TRUE(newton.solve(sys, 1e-12, 30, report)) << report.message;
  EXPECT_EQ(report.iterations, 3);
}

TEST(ChartNewton, SaysWhenItsBudgetRunsOut) {
  Director sys(Vector3d(0, 0, 1), Vector3d(1, 0, 0.5));
  sys.cap = 1e-3;
  ChartNewton newton;
  IterationReport report;
  EXPECT_FALSE(newton.solve(sys, 1e-12, 5, report));
  EXPECT_EQ(report.iterations, 5);
  EXPECT_EQ(report.message, "Newton did not converge within its budget");
}

}  // namespace
}  // namespace pageturn::solvers
