// What one implicit step or Newton iteration of a mass-spring model is made of,
// at a given grid (default 100x100): the unit costs, each the median of several
// repetitions at the state of a cantilever a few steps into its fall from flat
// (the survey integrator's own matrices), printed beside the figures for scale
// and the floor they put under the 100x100 targets (docs/architecture.md,
// "Targets").
//   spring_step_costs [MODEL] [NXxNY] [STEPS] [DT]
//   (default spring-dihedral 100x100 10, the model's own time step)
// CPU time of the process (CHOLMOD runs on this thread, sparse_solver.cpp).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "bench/spring_bench.hpp"
#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/solvers/sparse_solver.hpp"
#include "models/springs/spring_model.hpp"

using namespace pageturn::springs;
using namespace pageturn::solvers;

using namespace pageturn;

namespace {

/// Median CPU ms of @p reps calls of @p f.
double median_ms(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int k = 0; k < reps; ++k) {
    const double t0 = bench::cpu_seconds();
    f();
    t.push_back(1e3 * (bench::cpu_seconds() - t0));
  }
  return bench::median(t);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "spring-dihedral";
  Grid g{100, 100};
  if (argc > 2 && !bench::parse_grid(argv[2], g, 2, 1000)) return 2;
  const int steps = argc > 3 ? std::atoi(argv[3]) : 10;
  if (steps < 2 || steps > 10000) {
    std::fprintf(stderr, "bad step count (2..10000)\n");
    return 2;
  }
  const double dt = argc > 4 ? std::atof(argv[4]) : 0.0;
  if (!(dt >= 0 && dt <= 1)) {
    std::fprintf(stderr, "bad time step (0 for the model's default, else up to 1 s)\n");
    return 2;
  }
  ModelOptions o = bench::survey_fall(g, steps);
  o.time_step = dt;
  SpringModel* m = nullptr;
  const std::unique_ptr<PageModel> model = bench::make_spring_model(name, o, m);
  if (!model) return 2;
  int n = 0;
  bool measured = false;
  ReusedFactorSolver::Matrix previous;  // the matrix of the step before
  m->set_step_observer([&] {
    if (++n < steps) {
      if (n == steps - 1) previous = m->system(false).matrix();
      return;
    }
    if (n != steps) return;
    measured = true;
    // The model's own system and state; assemble() below only rewrites its
    // matrix (with Newmark's coefficients: the cost is the same for any).
    auto& sys = const_cast<SpringSystem&>(m->system(false));
    const ReusedFactorSolver::Matrix a = sys.matrix();  // this step's, as the integrator made it
    const Eigen::VectorXd x = m->positions();
    const double h = m->time_step();
    Eigen::VectorXd grad;
    const double t_grad = median_ms(9, [&] { sys.gradient(x, grad); });
    using L = SpringSystem::Linearization;
    const double t_exact =
        median_ms(5, [&] { sys.assemble(x, 4 / (h * h), 2 / h, 1.0, L::exact); });
    const double t_psd = median_ms(5, [&] { sys.assemble(x, 4 / (h * h), 2 / h, 1.0, L::psd); });
    const double t_smooth =
        median_ms(5, [&] { sys.assemble(x, 4 / (h * h), 2 / h, 1.0, L::smooth_psd); });
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(a.rows());
    Eigen::VectorXd y;
    const double t_matvec = median_ms(9, [&] { y = a * b; });
    ReusedFactorSolver solver;
    Eigen::VectorXd sol;
    const double t_first =
        median_ms(1, [&] { solver.solve(a, b, sol); });  // analysis + factor + solve
    const double t_factor = median_ms(3, [&] {
      solver.invalidate();
      sol.setZero(b.size());
      solver.solve(a, b, sol);
    });
    // With the factor of this very matrix: one back-substitution and the
    // residual's matrix-vector product (CG converges at once).
    const double t_solve = median_ms(9, [&] {
      sol.setZero(b.size());
      solver.solve(a, b, sol);
    });
    // How good a factor one step old is: preconditioned CG iterations on this
    // step's matrix to a relative residual of 1e-8 (right-hand side of ones).
    int stale_cg = -1;
    if (previous.rows() == a.rows() && previous.nonZeros() == a.nonZeros()) {
      ReusedFactorSolver old;
      Eigen::VectorXd tmp;
      old.solve(previous, b, tmp);
      old.tolerance = 1e-8;
      old.max_cg_iterations = 500;
      old.refactor_after = 0;
      tmp.setZero(b.size());
      const int cg0 = old.cg_iterations();
      if (old.solve(a, b, tmp) && old.factorizations() == 1) stale_cg = old.cg_iterations() - cg0;
    }
    std::printf("%s %dx%d, %ld unknowns, %ld nonzeros, after %d steps of %g s\n", name.c_str(),
                g.nx, g.ny, long(a.rows()), long(a.nonZeros()), steps, h);
    std::printf("  gradient (energy and forces)        %8.2f ms\n", t_grad);
    std::printf("  assembly, exact Hessian             %8.2f ms\n", t_exact);
    std::printf("  assembly, projected (psd)           %8.2f ms\n", t_psd);
    std::printf("  assembly, smooth projected          %8.2f ms\n", t_smooth);
    std::printf("  matrix-vector product               %8.2f ms\n", t_matvec);
    std::printf("  analysis + factorization + solve    %8.2f ms\n", t_first);
    std::printf(
        "  factorization + solve               %8.2f ms   for scale: ~1.5 s (Eigen/CHOLMOD, "
        "100x100)\n",
        t_factor);
    std::printf(
        "  solve with the factor of this matrix %7.2f ms   for scale: ~25 ms (one CG step: two\n"
        "                                                 back-substitutions, two products)\n",
        t_solve);
    if (stale_cg >= 0)
      std::printf(
          "  CG iterations to 1e-8 with the factor of the step before: %d (%.0f ms at %.1f ms "
          "each)\n",
          stale_cg, stale_cg * (t_solve / 2), t_solve / 2);
    const double floor_step = t_smooth + t_grad + t_solve;
    std::printf(
        "  an implicit step with one assembly, one gradient and one solve\n"
        "  (two back-substitutions), no new factor:\n"
        "                                      %8.2f ms   target at 100x100: <= 50 ms per implicit "
        "step\n",
        floor_step);
    std::printf(
        "  a Newton iteration with a new factor (exact assembly, gradient, factor):\n"
        "                                      %8.2f ms   target at 100x100: <= 100 ms per pose\n",
        t_exact + t_grad + t_factor);
  });
  Pose pose;
  try {
    model->pose_free(pose);
  } catch (const SolveError&) {
    // the step budget ran out mid-fall: expected (the measurement is done by then)
  }
  if (!measured) {
    std::fprintf(stderr, "the fall stopped before step %d\n", steps);
    return 1;
  }
  return 0;
}
