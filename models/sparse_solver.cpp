#include "models/sparse_solver.hpp"

#include <cmath>

namespace pageturn {

bool ReusedFactorSolver::factorize(const Matrix& a) {
  if (!analyzed_ || a.nonZeros() != nonzeros_ || a.rows() != size_) {
    ldlt_.analyzePattern(a);
    analyzed_ = true;
    nonzeros_ = a.nonZeros();
    size_ = a.rows();
  }
  ldlt_.factorize(a);
  ++factorizations_;
  have_factor_ = ldlt_.info() == Eigen::Success && ldlt_.vectorD().size() > 0 &&
                 ldlt_.vectorD().minCoeff() > 0.0 && std::isfinite(ldlt_.vectorD().sum());
  return have_factor_;
}

bool ReusedFactorSolver::solve(const Matrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const double bnorm = b.norm();
  if (bnorm == 0.0) {
    x.setZero();
    return true;
  }
  if (have_factor_ && a.rows() == size_ && a.nonZeros() == nonzeros_) {
    // Preconditioned CG with the previous factor as the preconditioner.
    if (x.size() != b.size() || !x.allFinite()) x = Eigen::VectorXd::Zero(b.size());
    Eigen::VectorXd r = b - a * x;
    Eigen::VectorXd z = ldlt_.solve(r);
    Eigen::VectorXd p = z;
    double rz = r.dot(z);
    bool ok = false;
    for (int it = 0; it < max_cg_iterations; ++it) {
      if (r.norm() <= tolerance * bnorm) {
        ok = true;
        break;
      }
      const Eigen::VectorXd ap = a * p;
      const double pap = p.dot(ap);
      ++cg_iterations_;
      // Negative curvature: A is not positive definite. Refactorizing cannot
      // help, so the factor is kept (it preconditions the caller's regularized
      // retry) and the caller is told.
      if (!(pap > 0.0)) return false;
      if (!(rz > 0.0)) break;
      const double alpha = rz / pap;
      x += alpha * p;
      r -= alpha * ap;
      z = ldlt_.solve(r);
      const double rz_new = r.dot(z);
      p = z + (rz_new / rz) * p;
      rz = rz_new;
    }
    if (ok || r.norm() <= tolerance * bnorm) return x.allFinite();
  }
  if (!factorize(a)) return false;
  x = ldlt_.solve(b);
  return x.allFinite();
}

}  // namespace pageturn
