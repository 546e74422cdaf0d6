// Benchmarks of the three mass-spring models (Google Benchmark).
//   <model>/<nx>x<ny>         the fast static Newton solver: a drag of the corner
//                             across the page in lattice steps of 0.01 W (the
//                             small pointer moves the viewer sends), each pose
//                             warm-started from the previous one: CPU time per
//                             pose (median and mean), Newton iterations per pose,
//                             factorizations;
//   <model>-survey/<nx>x<ny>  the survey's integrator in motion: the clamped
//                             cantilever falling from flat under gravity, each
//                             time step timed on its own: CPU ms per step
//                             (median and mean), factorizations, CG iterations;
//   100x100 is as make_model builds it: solved on 26x26 (kSpringPhysicsSide,
//   models/registry.cpp) and each pose resampled onto 100x100
//   (models/core/resample.hpp; bench/spring_resample_error measures what that
//   costs in accuracy);
//   <model>/100x100@<px>x<py>, <model>-survey/100x100@<px>x<py>
//                             the same, solved on a px×py physics grid;
//                             @100x100 is the 100x100 sheet itself.
// Each case prints the survey's Table 1 figure and the target (docs/architecture.md,
// "Targets") beside
// its own in the label. Times are CPU time of the process (CHOLMOD runs on the
// serial OpenBLAS), so other processes on the machine affect them little.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/spring_bench.hpp"
#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "models/springs/spring_model.hpp"

namespace pageturn {
using namespace pageturn::springs;
namespace {

using bench::cpu_seconds;
using bench::median;

double mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

const char* table1(int nx) {
  return nx >= 100 ? "Table 1: 6.4 s/iteration x ~30 per pose at 100x100"
                   : "Table 1: 0.016 s/iteration x ~400 per pose at 10x10";
}

/// The label's note for a case solved on another grid than its own: by
/// default (kSpringPhysicsSide) or on the case's physics grid.
std::string solved_on(const std::string& name, const ModelOptions& o) {
  if (!solved_on_another_grid(name, o)) return o.physics_grid ? "; the sheet itself" : "";
  std::string note = "; solved on ";  // (appended: GCC 12 warns on "…" + std::string&&)
  note += to_string(solved_grid(name, o));
  note += o.physics_grid ? ", resampled" : " (the default), resampled";
  return note;
}

void fast_pose(benchmark::State& state, const std::string& name, Grid grid,
               std::optional<Grid> physics, int poses_per_run) {
  ModelOptions o;
  o.grid = grid;
  o.physics_grid = physics;
  // Solved on 100x100: a budget of 200 Newton iterations per pose (each is
  // ~0.1-0.5 s there; spring-bend's Newton does not converge and would spend
  // the default 2000 on every pose).
  o.max_iterations = solved_grid(name, o).nx >= 100 ? 200 : 2000;
  auto model = make_model(name, o);
  SpringModel* m = bench::solved_spring_model(*model);
  Pose pose;
  const double w = o.sheet.width;
  double x = 0.95 * w;
  try {
    model->pose_free(pose);                               // at rest on the stack, not timed
    model->pose(Pointer{x, 0.01, Corner::bottom}, pose);  // first lift, not timed
  } catch (const SolveError& e) {
    state.SkipWithError((std::string("the untimed first lift failed: ") + e.what()).c_str());
    return;
  }
  std::vector<double> ms;
  long iterations = 0, failures = 0;
  const int f0 = m->linear_solver().factorizations();
  const int cg0 = m->linear_solver().cg_iterations();
  for (auto _ : state) {
    for (int k = 0; k < poses_per_run; ++k) {
      x -= 0.01 * w;  // the next lattice pose of a turn, warm-started
      if (x < -w) x = 0.95 * w;
      const double t0 = cpu_seconds();
      try {
        model->pose(Pointer{x, 0.01, Corner::bottom}, pose);
        iterations += pose.iterations;
      } catch (const SolveError&) {
        ++failures;
      }
      ms.push_back(1e3 * (cpu_seconds() - t0));
      benchmark::DoNotOptimize(pose.vertices.data());
    }
  }
  const double poses = double(ms.size());
  const double ok = std::max(1.0, poses - double(failures));
  const double med = median(ms);
  state.counters["median_ms_per_pose"] = med;
  state.counters["mean_ms_per_pose"] = mean(ms);
  state.counters["iterations_per_pose"] = double(iterations) / ok;
  state.counters["ms_per_iteration"] =
      iterations > 0 ? std::accumulate(ms.begin(), ms.end(), 0.0) / double(iterations) : 0.0;
  state.counters["poses"] = poses;
  state.counters["failed_poses"] = double(failures);
  state.counters["factorizations"] = double(m->linear_solver().factorizations() - f0);
  state.counters["cg_per_pose"] = double(m->linear_solver().cg_iterations() - cg0) / poses;
  const bool big = grid.nx >= 100;
  state.SetLabel(std::string(table1(grid.nx)) + "; target <= 100 ms per pose at 100x100" +
                 (big ? (med <= 100 ? ": met (median)" : ": missed (median)") : "") +
                 solved_on(name, o));
}

void survey_step(benchmark::State& state, const std::string& name, Grid grid,
                 std::optional<Grid> physics, int steps) {
  ModelOptions o = bench::survey_fall(grid, steps);
  o.physics_grid = physics;
  // BDF2 at its default 20 ms diverges at 100x100 in this fall (strain 0.81 at
  // step 7; spring-bend's one-sided springs, not the solver): 5 ms there.
  const bool bdf2_small_step = name == "spring-bend" && solved_grid(name, o).nx >= 100;
  if (bdf2_small_step) o.time_step = 0.005;
  auto model = make_model(name, o);
  SpringModel* m = bench::solved_spring_model(*model);
  Pose pose;
  std::vector<double> ms;
  std::string error;
  double last = 0;
  m->set_step_observer([&] {
    const double now = cpu_seconds();
    ms.push_back(1e3 * (now - last));
    last = now;
  });
  const int f0 = m->linear_solver().factorizations();
  const int cg0 = m->linear_solver().cg_iterations();
  for (auto _ : state) {
    last = cpu_seconds();
    try {
      model->pose_free(pose);  // rarely at rest within the budget
    } catch (const SolveError& e) {
      // the budget of steps ran out (or it diverged: reported below)
      if (int(ms.size()) < steps) error = e.what();
    }
    state.PauseTiming();
    m->reset();  // (the resampling model holds no state of its own)
    state.ResumeTiming();
  }
  const double med = median(ms);
  const double n = std::max<double>(1.0, double(ms.size()));
  state.counters["median_ms_per_step"] = med;
  state.counters["mean_ms_per_step"] = mean(ms);
  state.counters["steps"] = double(ms.size());
  state.counters["dt"] = m->time_step();
  state.counters["factorizations"] = double(m->linear_solver().factorizations() - f0);
  state.counters["cg_per_step"] = double(m->linear_solver().cg_iterations() - cg0) / n;
  const bool explicit_step = name == "spring-basic";
  const double target = explicit_step ? 5 : 50;
  std::string label = std::string(table1(grid.nx)) + "; target at 100x100 <= " +
                      (explicit_step ? "5 ms per explicit step" : "50 ms per implicit step");
  if (grid.nx >= 100) label += med <= target ? ": met (median)" : ": missed (median)";
  if (bdf2_small_step) label += "; dt 5 ms (20 ms diverges at 100x100)";
  label += solved_on(name, o);
  if (!error.empty()) label += "; stopped early: " + error;
  state.SetLabel(label);
}

}  // namespace
}  // namespace pageturn

// Registered by hand so the names are exactly <model>/<nx>x<ny> (and
// <model>/100x100@<px>x<py> for a physics grid).
static void register_all() {
  using pageturn::Grid;
  struct Case {
    Grid grid;
    std::optional<Grid> physics;
  };
  // 100x100 as make_model builds it (solved on 26x26, kSpringPhysicsSide),
  // the 100x100 sheet itself, and solved on 34x34.
  const Case cases[] = {{Grid{10, 10}, {}},
                        {Grid{16, 24}, {}},
                        {Grid{100, 100}, {}},
                        {Grid{100, 100}, Grid{100, 100}},
                        {Grid{100, 100}, Grid{34, 34}}};
  for (const char* name : {"spring-basic", "spring-bend", "spring-dihedral"}) {
    for (const Case& c : cases) {
      pageturn::ModelOptions named;
      named.grid = c.grid;
      named.physics_grid = c.physics;
      const std::string grid = pageturn::bench::grid_name(named);
      // Poses of the drag and steps of the fall: enough for a median (the
      // full 100x100 grid is slow: fewer there).
      const bool big = c.grid.nx >= 100;
      const bool slow = pageturn::solved_grid(name, named).nx >= 100;
      const int poses = slow ? 5 : 30;
      const int steps = big ? (std::string(name) == "spring-basic" ? 400 : 40) : 200;
      benchmark::RegisterBenchmark((std::string(name) + "/" + grid).c_str(),
                                   [name, c, poses](benchmark::State& s) {
                                     pageturn::fast_pose(s, name, c.grid, c.physics, poses);
                                   })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
      benchmark::RegisterBenchmark((std::string(name) + "-survey/" + grid).c_str(),
                                   [name, c, steps](benchmark::State& s) {
                                     pageturn::survey_step(s, name, c.grid, c.physics, steps);
                                   })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
    }
  }
}

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
