#pragma once
/// @file A symmetric sparse solver that reuses its factorization (shared by the
/// physical models' Newton and implicit integrators).
///
/// A fresh sparse Cholesky of a 100×100 sheet costs about 1.5 s here (DESIGN.md),
/// one solve with the factor about 25 ms. Consecutive matrices of a warm-started
/// Newton iteration or of small time steps differ little, so solve() first runs
/// conjugate gradients on the new matrix preconditioned by the *old* factor; only
/// when that does not converge within a few iterations (or meets negative
/// curvature) does it refactorize. The symbolic analysis is done once per
/// sparsity pattern.

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace pageturn {

class ReusedFactorSolver {
 public:
  using Matrix = Eigen::SparseMatrix<double>;

  /// Solves A x = b for symmetric A (full storage; the factor reads the lower
  /// triangle). @p x is an initial guess on entry. Returns false when A could not
  /// be factorized or is not positive definite (the caller regularizes): either
  /// the preconditioned CG met negative curvature (the old factor is kept, so
  /// the caller's regularized retry is preconditioned by it without a new
  /// factorization) or a fresh factorization had a non-positive pivot.
  bool solve(const Matrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x);

  /// Drops the factor (e.g. after a reset); the next solve factorizes.
  void invalidate() { have_factor_ = false; }

  int factorizations() const { return factorizations_; }
  int cg_iterations() const { return cg_iterations_; }
  /// Relative residual target of the preconditioned CG.
  double tolerance = 1e-10;
  /// Preconditioned CG iterations allowed before refactorizing.
  int max_cg_iterations = 12;

 private:
  bool factorize(const Matrix& a);
  Eigen::SimplicialLDLT<Matrix> ldlt_;
  bool analyzed_ = false;
  bool have_factor_ = false;
  Eigen::Index nonzeros_ = -1, size_ = -1;
  int factorizations_ = 0, cg_iterations_ = 0;
};

}  // namespace pageturn
