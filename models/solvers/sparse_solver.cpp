#include "models/solvers/sparse_solver.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include <Eigen/CholmodSupport>

namespace pageturn::solvers {

namespace {
/// CG iterations per solve that a fresh factor of a nearby matrix needs anyway.
constexpr int kBaselineIterations = 2;

/// Keeps CHOLMOD and its BLAS on the calling thread, and makes them safe to
/// call from several threads at once (the precompute runs one solver per core).
///
/// - CHOLMOD 3 (SuiteSparse 5.12, Debian 12) runs loops of its supernodal
///   factorization in OpenMP teams of a fixed 4 threads whatever the machine,
///   and libgomp's idle team threads spin: with one solver per core that
///   oversubscribes the cores. An OpenMP max-active-levels of 0 makes every
///   parallel region the calling thread meets run on that thread alone (OpenMP
///   5.0 §2.6.1); it is a per-thread setting in libgomp, so it is set once per
///   thread.
/// - OpenBLAS's threaded build would split each dense supernode update over
///   the cores too; it is told to use one thread (a process-wide setting).
/// - OpenBLAS's serial build (libopenblas0-serial) is not safe to call from two
///   threads at once: two lattice lines swept in parallel gave a different
///   table on every run. When that build is the one loaded, calls are
///   serialized by blas_lock() (correct, but no parallel speed-up); scripts/setup
///   installs the threaded build, which needs no lock.
/// Looked up at run time: the OpenMP runtime and the BLAS are whichever CHOLMOD
/// was linked with, not something this build links.
struct BlasRuntime {
  bool needs_lock = false;
  std::mutex mutex;
  BlasRuntime() {
    using SetThreads = void (*)(int);
    using GetParallel = int (*)();
    if (const auto set_threads =
            reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
      set_threads(1);
    if (const auto get_parallel =
            reinterpret_cast<GetParallel>(dlsym(RTLD_DEFAULT, "openblas_get_parallel")))
      needs_lock = get_parallel() == 0;  // 0: the serial build
  }
};

BlasRuntime& blas_runtime() {
  static BlasRuntime runtime;
  return runtime;
}

/// Held around every CHOLMOD call: empty unless the BLAS is OpenBLAS's serial build.
std::unique_lock<std::mutex> blas_lock() {
  BlasRuntime& rt = blas_runtime();
  return rt.needs_lock ? std::unique_lock<std::mutex>(rt.mutex) : std::unique_lock<std::mutex>();
}

void keep_cholmod_on_this_thread() {
  thread_local bool done = false;
  if (done) return;
  done = true;
  (void)blas_runtime();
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
  const auto lock = blas_lock();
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

}  // namespace pageturn::solvers
