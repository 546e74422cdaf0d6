#include "models/sparse_solver.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>

#include <Eigen/CholmodSupport>

namespace pageturn {

namespace {
/// CG iterations per solve that a fresh factor of a nearby matrix needs anyway.
constexpr int kBaselineIterations = 2;

/// Keeps CHOLMOD on the calling thread. CHOLMOD 3 (SuiteSparse 5.12, Debian 12)
/// runs loops of its supernodal factorization in OpenMP teams of a fixed
/// CHOLMOD_OMP_NUM_THREADS = 4 threads, whatever the machine, and libgomp's
/// idle team threads spin. Every caller here already runs one solver per core
/// (the precompute sweeps a lattice line per core), so on this 2-core machine
/// the demo precompute ran 8 threads on 2 cores: 112 s user + 19.5 s system CPU
/// for 74 s wall on 2 threads, against 78 + 2.5 s for 81 s wall on one. An
/// OpenMP max-active-levels of 0 makes every parallel region the calling thread
/// meets inactive, run by that thread alone (OpenMP 5.0 §2.6.1, whatever its
/// num_threads clause); it is a per-thread setting in libgomp, so it is set once
/// per thread. Looked up at run time: the OpenMP runtime is whichever CHOLMOD
/// was linked with (none: nothing to do), not something this build links.
void keep_cholmod_on_this_thread() {
  thread_local bool done = false;
  if (done) return;
  done = true;
  using SetLevels = void (*)(int);
  static const auto set_levels =
      reinterpret_cast<SetLevels>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
  if (set_levels != nullptr) set_levels(0);
}
}  // namespace

struct ReusedFactorSolver::Factor {
  Factor() {
    // The library never writes to stderr: a non-positive pivot is an answer
    // (false), not a message; and stop at the first one (nothing after it is used).
    llt.cholmod().print = 0;
    llt.cholmod().quick_return_if_not_posdef = 1;
  }
  Eigen::CholmodSupernodalLLT<Matrix, Eigen::Lower> llt;
};

ReusedFactorSolver::ReusedFactorSolver() : factor_(std::make_unique<Factor>()) {}
ReusedFactorSolver::~ReusedFactorSolver() = default;

bool ReusedFactorSolver::factorize(const Matrix& a) {
  auto& llt = factor_->llt;
  if (!analyzed_ || a.nonZeros() != nonzeros_ || a.rows() != size_) {
    llt.analyzePattern(a);
    analyzed_ = true;
    nonzeros_ = a.nonZeros();
    size_ = a.rows();
  }
  llt.factorize(a);
  ++factorizations_;
  excess_ = 0;
  have_factor_ = llt.info() == Eigen::Success;
  return have_factor_;
}

bool ReusedFactorSolver::solve(const Matrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  keep_cholmod_on_this_thread();
  const double bnorm = b.norm();
  if (bnorm == 0.0) {
    x.setZero(b.size());
    last_residual_ = 0;
    return true;
  }
  auto& llt = factor_->llt;
  const bool stale = refactor_after > 0 && excess_ > refactor_after;
  if (have_factor_ && !stale && a.rows() == size_ && a.nonZeros() == nonzeros_) {
    // Preconditioned CG with the previous factor as the preconditioner.
    if (x.size() != b.size() || !x.allFinite()) x = Eigen::VectorXd::Zero(b.size());
    Eigen::VectorXd r = b - a * x;
    Eigen::VectorXd z = llt.solve(r);
    Eigen::VectorXd p = z;
    Eigen::VectorXd ap;
    double rz = r.dot(z);
    auto converged = [&] {
      return r.norm() <= tolerance * bnorm ||
             (absolute_tolerance > 0 && r.lpNorm<Eigen::Infinity>() <= absolute_tolerance);
    };
    bool ok = false;
    int it = 0;
    for (; it < max_cg_iterations; ++it) {
      if (converged()) {
        ok = true;
        break;
      }
      ap.noalias() = a * p;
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
      z = llt.solve(r);
      const double rz_new = r.dot(z);
      p = z + (rz_new / rz) * p;
      rz = rz_new;
    }
    excess_ += std::max(0, it - kBaselineIterations);
    if (ok || converged()) {
      last_residual_ = r.norm() / bnorm;
      return x.allFinite();
    }
  }
  if (!factorize(a)) return false;
  x = llt.solve(b);
  last_residual_ = 0;
  return x.allFinite();
}

}  // namespace pageturn
