#pragma once
/// @file A symmetric sparse solver that reuses its factorization (shared by the
/// physical models' Newton and implicit integrators).
///
/// The factorization is CHOLMOD's supernodal Cholesky (SuiteSparse, AMD ordering,
/// dense supernodes through BLAS): on the 100×100 spring matrices (29,700
/// unknowns, 1.48M nonzeros) a factorization costs ~200 ms and a back-substitution
/// ~12 ms (tools/spring_step_costs); Eigen's SimplicialLDLT takes about ten and
/// two times as long. Consecutive matrices of a warm-started Newton iteration
/// or of small time steps differ little, so solve() first runs conjugate gradients
/// on the new matrix preconditioned by the *old* factor; only when that does not
/// converge within a few iterations (or meets negative curvature) does it
/// refactorize. The symbolic analysis is done once per sparsity pattern.
///
/// Cholesky (LLᵀ) rather than LDLᵀ: every caller only needs to know whether the
/// matrix is positive definite, and regularizes when it is not (the static
/// Newton falls back to the projected Hessian and raises its Levenberg–Marquardt
/// shift; Newmark's and BDF2's matrices, on the smooth projected Hessian, are
/// positive definite by construction); a Cholesky that meets a non-positive pivot
/// answers exactly that.

#include <memory>

#include <Eigen/SparseCore>

namespace pageturn::solvers {

class ReusedFactorSolver {
 public:
  using Matrix = Eigen::SparseMatrix<double>;

  ReusedFactorSolver();
  ~ReusedFactorSolver();
  ReusedFactorSolver(const ReusedFactorSolver&) = delete;
  ReusedFactorSolver& operator=(const ReusedFactorSolver&) = delete;

  /// Solves A x = b for symmetric A (full storage; the factor reads the lower
  /// triangle). @p x is an initial guess on entry. Returns false when A could not
  /// be factorized or is not positive definite (the caller regularizes): either
  /// the preconditioned CG met negative curvature (the old factor is kept, so
  /// the caller's regularized retry is preconditioned by it without a new
  /// factorization) or a fresh factorization had a non-positive pivot.
  bool solve(const Matrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x);

  /// Drops the factor (e.g. after a reset); the next solve factorizes.
  void invalidate() { have_factor_ = false; }
  bool has_factor() const { return have_factor_; }

  int factorizations() const { return factorizations_; }
  int cg_iterations() const { return cg_iterations_; }
  /// Relative residual target of the preconditioned CG: ‖b − A x‖₂ ≤ tolerance ‖b‖₂.
  double tolerance = 1e-10;
  /// Absolute target, also enough: ‖b − A x‖∞ ≤ absolute_tolerance (in the
  /// units of b; the callers use a force or impulse small against a vertex's
  /// weight). 0: off.
  double absolute_tolerance = 0;
  /// Preconditioned CG iterations allowed before refactorizing.
  int max_cg_iterations = 12;
  /// Refactorize when it pays (ski rental): the CG iterations beyond
  /// kBaselineIterations per solve, summed since the last factorization, are
  /// what the stale factor has cost; once they pass this (a factorization's
  /// cost in back-substitutions: ~20–25 at 100×100, tools/spring_step_costs),
  /// the next solve factorizes its matrix first. At most twice the cost of the best
  /// refactoring schedule in hindsight. 0: only when CG fails.
  int refactor_after = 25;
  /// Relative residual ‖b − A x‖₂/‖b‖₂ of the last successful solve (0 after a
  /// fresh factorization, where it is rounding).
  double last_residual() const { return last_residual_; }

 private:
  struct Factor;
  bool factorize(const Matrix& a);
  std::unique_ptr<Factor> factor_;
  bool analyzed_ = false;
  bool have_factor_ = false;
  Eigen::Index nonzeros_ = -1, size_ = -1;
  int factorizations_ = 0, cg_iterations_ = 0;
  int excess_ = 0;  ///< CG iterations past the baseline since the last factorization
  double last_residual_ = 0;
};

}  // namespace pageturn::solvers
