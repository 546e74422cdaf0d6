#pragma once
/// @file Newton's method in local charts, for a discretization whose unknowns
/// are not all added to: the shell's directors are turned by rotations (a
/// retraction onto the unit sphere), so each step is solved in the chart of the
/// current state and then mapped back. Full steps, which the system may scale
/// down to keep its chart small; a diagonal shift where the tangent is not
/// positive definite; the last factor kept while the residual falls fast.
///
/// Why not the Levenberg–Marquardt iteration of newton.hpp: that one accepts
/// or refuses a step by the energy it reaches, which suits the mass-spring
/// sheet. On the shell, whose membrane is 10⁴–10⁶ times stiffer than its
/// bending, the linear predictor of a rotation θ stretches the membrane by
/// ½θ², so an energy test accepts only tiny steps, while the next full step
/// removes that stretch. The shell's continuation (solvers/continuation.hpp)
/// keeps each solve close enough to its answer for full steps.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "models/solvers/skyline.hpp"

namespace pageturn::solvers {

/// What a Newton solve (or a run of them) reports.
struct IterationReport {
  int iterations = 0;      ///< Newton iterations (or time steps, for a stepper's report)
  int factorizations = 0;  ///< numeric factorisations
  double residual = 0;     ///< the last residual the system measured
  std::string message;     ///< why it failed, when it did
};

/// The system Newton solves: its state, gradient and tangent on the free
/// dofs, and how a step is taken.
class ChartedSystem {
 public:
  virtual ~ChartedSystem() = default;
  /// Whether a prescribed dof still has a gap to close (then Newton takes a
  /// step even at a zero residual). Called first in each iteration.
  virtual bool moving() = 0;
  /// Gradient at the current state and, with @p tangent, the tangent into
  /// tangent(); into @p rhs the Newton right-hand side on the free dofs, −g
  /// (minus a moving prescribed dof's coupling with @p coupling). Returns the
  /// energy (only its finiteness is used).
  virtual double assemble(bool tangent, bool coupling, Eigen::VectorXd& rhs) = 0;
  /// The residual of the last assemble(), and whether it is within @p tol.
  virtual double residual(double tol, bool& converged) const = 0;
  /// The free–free tangent (lower triangle) of the last assemble with one.
  virtual const Eigen::SparseMatrix<double>& tangent() const = 0;
  /// Candidate orderings of the free dofs for the profile factor: the one
  /// with the smallest envelope is used.
  virtual std::vector<std::vector<int>> orderings() const = 0;
  /// Takes the step @p df (free dofs), scaled down as the chart needs; false
  /// with @p why when the step or the state it reaches is not finite.
  virtual bool take_step(const Eigen::VectorXd& df, std::string& why) = 0;
};

class ChartNewton {
 public:
  /// Newton on @p sys until its residual is within @p tol and nothing
  /// prescribed moves, at most @p budget iterations; counts into @p report.
  bool solve(ChartedSystem& sys, double tol, int budget, IterationReport& report);
  /// The tangent's pattern changed: analyze again before the next factor.
  void pattern_changed() {
    analyzed_ = false;
    factor_valid_ = false;
  }

 private:
  /// Factorizes K + μ diag(K), μ from a tenth of the last shift that worked
  /// up ×10, until positive definite (a descent direction).
  bool factorize(const ChartedSystem& sys, IterationReport& report);

  SkylineLdlt factor_;
  bool analyzed_ = false;
  bool factor_valid_ = false;  // factor_ holds a factor of the current pattern
  double shift_ = 0;
};

}  // namespace pageturn::solvers
