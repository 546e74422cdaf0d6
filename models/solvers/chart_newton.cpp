#include "models/solvers/chart_newton.hpp"

#include <cmath>
#include <utility>

namespace pageturn::solvers {

bool ChartNewton::factorize(const ChartedSystem& sys, IterationReport& report) {
  const auto& K = sys.tangent();
  if (!analyzed_) {
    bool first = true;
    for (const auto& order : sys.orderings()) {
      SkylineLdlt candidate;
      candidate.analyze(K, order);
      if (first || candidate.envelope() < factor_.envelope()) factor_ = std::move(candidate);
      first = false;
    }
    analyzed_ = true;
  }
  double mu = shift_ > 0 ? shift_ / 10 : 0;
  if (mu < 1e-10) mu = 0;
  for (int attempt = 0; attempt < 16; ++attempt) {
    ++report.factorizations;
    if (factor_.factorize(K, mu)) {
      shift_ = mu;
      return true;
    }
    mu = mu == 0 ? 1e-8 : mu * 10;
  }
  report.message = "tangent stiffness could not be made positive definite";
  return false;
}

bool ChartNewton::solve(ChartedSystem& sys, double tol, int budget, IterationReport& report) {
  Eigen::VectorXd rhs, df;
  double last_residual = -1;
  bool fast_converging = false;
  for (int it = 0; it < budget; ++it) {
    const bool moving = sys.moving();
    // Lazy tangent: while the residual falls ×10 per iteration, the last factor
    // is kept (one solve instead of an assembly and a factorisation, 2/3 of an
    // iteration's time on the shell at 10 × 10); a slower step brings the fresh
    // tangent back.
    const bool reuse = factor_valid_ && fast_converging && !moving;
    const double energy = sys.assemble(!reuse, moving, rhs);
    bool ok = false;
    report.residual = sys.residual(tol, ok);
    if (!std::isfinite(energy)) {
      report.message = "non-finite energy";
      return false;
    }
    if (ok && !moving) return true;
    fast_converging = last_residual > 0 && report.residual < 0.1 * last_residual;
    if (reuse && !fast_converging) sys.assemble(true, false, rhs);  // start afresh
    const bool refactor = !(reuse && fast_converging);
    last_residual = report.residual;
    if (refactor) {
      factor_valid_ = false;
      if (!factorize(sys, report)) return false;
      factor_valid_ = true;
    }
    factor_.solve(rhs, df);
    ++report.iterations;
    if (!sys.take_step(df, report.message)) return false;
  }
  if (report.message.empty()) report.message = "Newton did not converge within its budget";
  return false;
}

}  // namespace pageturn::solvers
