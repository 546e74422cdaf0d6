// Stability sweep of the three mass-spring models, a driver outside
// ctest (minutes at 16×24 and 100×100; the ctest sweep is the 5×5 one in
// test_spring_models). For every model × solver × grid × time step ×
// stiffness it poses the free cantilever (clamped spine, no support) and then
// abrupt pointer jumps across the page, and records per run:
//   R n   at rest after n steps (Newton iterations for the fast solver)
//   N     stable but not at rest within the step budget (reported as SolveError)
//   D:why divergence reported as SolveError (why: strain, kinetic, energy,
//         non-finite, Newton, pd = matrix not positive definite)
//   BAD   a contract violation: a non-finite pose or state, or a model not
//         reset to its last valid pose after the error (exit status 1)
// Usage: spring_stability_sweep [grids...] [models...] [solvers...] (grids e.g.
// 5x5 10x10 16x24 100x100, default 5x5 10x10 16x24; models spring-basic,
// spring-bend, spring-dihedral, default all three; solvers survey, fast,
// default both: `fast` alone is the Newton rows, ~1 min). Budgets: 3000 steps
// (5x5, 10x10), 600 (16x24), 3 (100x100: a few steps, to see whether the first
// steps stay sane); the model's own budget for the default time step at 5x5.
// `full`: grids over 2,000 vertices get the same runs as the small ones (the
// jumps too, the default budgets) at E x1 only — for the Newton rows at
// 100x100 (`spring_stability_sweep 100x100 fast full spring-bend
// spring-dihedral`, ~15 min).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "models/springs/spring_model.hpp"

using namespace pageturn::springs;

using namespace pageturn;

namespace {

int violations = 0;

std::string why(const std::string& msg) {
  if (msg.find("not at rest") != std::string::npos) return "N";
  for (const auto& [key, tag] :
       std::vector<std::pair<std::string, std::string>>{{"strain", "strain"},
                                                        {"kinetic", "kinetic"},
                                                        {"mechanical energy", "energy"},
                                                        {"non-finite", "non-finite"},
                                                        {"Newton did not converge", "Newton"},
                                                        {"positive definite", "pd"}})
    if (msg.find(key) != std::string::npos) return std::string("D:").append(tag);
  return "D:other";
}

bool finite_pose(const Pose& p) {
  for (const auto& v : p.vertices)
    if (!finite(v)) return false;
  return !p.vertices.empty();
}

/// One pose call: the outcome code, checking the contract on both paths.
template <class Call>
std::string attempt(SpringModel& m, Call&& call) {
  const Eigen::VectorXd before = m.positions();
  Pose p;
  try {
    call(p);
    if (!finite_pose(p) || !m.positions().allFinite()) {
      ++violations;
      return "BAD(non-finite pose)";
    }
    char code[24];
    std::snprintf(code, sizeof code, "R%d", p.iterations);
    return code;
  } catch (const SolveError& e) {
    if (!m.positions().allFinite() || (m.positions() - before).norm() != 0.0 ||
        !p.vertices.empty()) {
      ++violations;
      return "BAD(not reset)";
    }
    return why(e.what());
  }
}

ModelOptions options(const std::string& solver, Grid grid, double dt, double scale, int budget) {
  ModelOptions o;
  o.sheet = {0.15, 0.22};
  o.grid = grid;
  o.physics_grid = grid;  // the integrators on the sheet itself, not kSpringPhysicsSide
  o.spine = Spine::clamped;
  o.support = Support::none;
  o.solver = solver;
  o.time_step = dt;
  o.stiffness_scale = scale;
  o.max_iterations = budget;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> all = {"spring-basic", "spring-bend", "spring-dihedral"};
  std::vector<Grid> grids;
  std::vector<std::string> models, solvers;
  bool full = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (std::find(all.begin(), all.end(), arg) != all.end()) {
      models.push_back(arg);
      continue;
    }
    if (arg == "survey" || arg == "fast") {
      solvers.push_back(arg);
      continue;
    }
    if (arg == "full") {
      full = true;
      continue;
    }
    Grid g{};
    char tail = 0;
    if (std::sscanf(argv[a], "%dx%d%c", &g.nx, &g.ny, &tail) != 2 || g.nx < 2 || g.ny < 2) {
      std::fprintf(stderr, "bad argument '%s' (want a grid NXxNY, a model or a solver name)\n",
                   argv[a]);
      return 2;
    }
    grids.push_back(g);
  }
  if (grids.empty()) grids = {{5, 5}, {10, 10}, {16, 24}};
  if (models.empty()) models = all;
  if (solvers.empty()) solvers = {"survey", "fast"};
  std::printf("%-16s %-14s %-7s %-9s %-5s %-12s %s\n", "model", "solver", "grid", "dt", "E x",
              "cantilever", "jumps x = +0.14, -0.14, +0.12, -0.05 (stack, hinged)");
  for (const Grid& g : grids) {
    const bool huge = g.nx * g.ny > 2000;
    // Only a few steps at 100x100 unless `full`.
    const bool brief = huge && !full;
    const int budget = brief ? 3 : (g.nx * g.ny > 200 ? 600 : 3000);
    for (const std::string& name : models) {
      for (const std::string& solver : solvers) {
        // dt 0: the model's default (explicit Euler: its automatic step).
        const std::vector<double> dts = solver == "fast"
                                            ? std::vector<double>{0.0}
                                            : std::vector<double>{0.0, 0.001, 0.01, 0.1};
        for (double dt : dts) {
          for (double scale : {0.1, 1.0, 10.0}) {
            if (huge && scale != 1.0) continue;
            const auto t0 = std::chrono::steady_clock::now();
            // The fast solver's budget is Newton iterations: its default (3000),
            // except at 100×100 (a few iterations, ~2 s each).
            // The survey's defaults on the smallest grid get the model's own
            // budget (explicit Euler: 2e6 steps of microseconds), to show that
            // the defaults come to rest.
            const int b =
                solver == "fast" ? (brief ? 3 : 0) : (dt == 0 && g.nx * g.ny <= 25 ? 0 : budget);
            auto model = make_model(name, options(solver, g, dt, scale, b));
            auto* m = dynamic_cast<SpringModel*>(model.get());
            const std::string cant = attempt(*m, [&](Pose& p) { m->pose_free(p); });
            // Abrupt jumps: hinged spine on the stack, the corner driven.
            std::string jumps;
            if (!brief) {
              ModelOptions o = options(solver, g, dt, scale, b);
              o.spine = Spine::hinged;
              o.support = Support::stack;
              auto jm = make_model(name, o);
              auto* sm = dynamic_cast<SpringModel*>(jm.get());
              for (double x : {0.14, -0.14, 0.12, -0.05}) {
                jumps += attempt(*sm, [&](Pose& p) {
                  sm->pose(Pointer{x, 0.01, Corner::bottom}, p);
                });
                jumps += ' ';
              }
            }
            const double secs =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            char grid[16], dtcol[24];
            std::snprintf(grid, sizeof grid, "%dx%d", g.nx, g.ny);
            if (solver == "fast")
              std::snprintf(dtcol, sizeof dtcol, "-");
            else
              std::snprintf(dtcol, sizeof dtcol, "%g%s", dt > 0 ? dt : m->time_step(),
                            dt > 0 ? "" : "*");
            std::printf("%-16s %-14s %-7s %-9s %-5g %-12s %s(%.0f s)\n", name.c_str(),
                        solver == "fast" ? "newton" : m->solver().c_str(), grid, dtcol, scale,
                        cant.c_str(), jumps.c_str(), secs);
            std::fflush(stdout);
          }
        }
      }
    }
  }
  std::printf("contract violations (non-finite pose or state, model not reset): %d\n", violations);
  return violations == 0 ? 0 : 1;
}
