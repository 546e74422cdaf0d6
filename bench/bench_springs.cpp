// Benchmarks of the three mass-spring models (Google Benchmark).
//   <model>/<nx>x<ny>         the fast static Newton solver: time per pose on a
//                             warm-started sweep of the corner, Newton
//                             iterations per pose, time per iteration;
//   <model>-survey/<nx>x<ny>  the survey's integrator: time per time step.
// Each case prints the survey's Table 1 figure and the DESIGN.md target beside
// its own in the label.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <utility>

#include "models/error.hpp"
#include "models/model.hpp"
#include "models/spring_model.hpp"

namespace pageturn {
namespace {

const char* table1(int nx) {
  return nx >= 100 ? "Table 1: 6.4 s/iteration x ~30 per pose at 100x100"
                   : "Table 1: 0.016 s/iteration x ~400 per pose at 10x10";
}

void fast_pose(benchmark::State& state, const std::string& name, Grid grid) {
  // 10x10 and 16x24: the warm-started drag of the corner across the page
  // (lattice step 0.01 W), time and Newton iterations per pose. 100x100: a full
  // pose is minutes here (every iteration that cannot reuse the factor pays a
  // fresh 1.5 s factorization), so the case runs a budget of Newton iterations
  // on the clamped cantilever and reports the time per iteration; per pose is
  // that times the iterations per pose measured at 16x24 (README).
  ModelOptions o;
  o.grid = grid;
  const bool big = grid.nx >= 100;
  if (big) {
    o.spine = Spine::clamped;
    o.support = Support::none;
    o.max_iterations = 4;
  } else {
    o.max_iterations = 2000;
  }
  auto model = make_model(name, o);
  auto* m = dynamic_cast<SpringModel*>(model.get());
  Pose pose;
  const double w = o.sheet.width;
  double x = 0.95 * w;
  if (!big) {
    try {
      model->pose_free(pose);  // at rest on the stack, not timed
      model->pose(Pointer{x, 0.01, Corner::bottom}, pose);  // first lift, not timed
    } catch (const SolveError& e) {
      state.SkipWithError(e.what());
      return;
    }
  }
  long iterations = 0, poses = 0, failures = 0;
  const int f0 = m->linear_solver().factorizations();
  for (auto _ : state) {
    if (big) {
      try {
        model->pose_free(pose);
        iterations += pose.iterations;
      } catch (const SolveError&) {
        iterations += o.max_iterations;  // the budget ran out: that many iterations
      }
      state.PauseTiming();
      m->reset();
      state.ResumeTiming();
    } else {
      x -= 0.01 * w;  // the next lattice pose of a turn, warm-started
      if (x < -w) x = 0.95 * w;
      try {
        model->pose(Pointer{x, 0.01, Corner::bottom}, pose);
        iterations += pose.iterations;
      } catch (const SolveError&) {
        ++failures;
      }
    }
    ++poses;
    benchmark::DoNotOptimize(pose.vertices.data());
  }
  if (!big)
    state.counters["iterations_per_pose"] =
        benchmark::Counter(double(iterations) / std::max(1L, poses - failures));
  state.counters["s_per_iteration"] =
      benchmark::Counter(double(iterations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["failed_poses"] = benchmark::Counter(double(failures));
  state.counters["factorizations"] = benchmark::Counter(double(m->linear_solver().factorizations() - f0));
  state.SetLabel(std::string(table1(o.grid.nx)) +
                 (big ? "; time is per 4 Newton iterations; target <= 100 ms per pose"
                      : "; target <= 100 ms per pose at 100x100"));
}

void survey_step(benchmark::State& state, const std::string& name, Grid grid) {
  ModelOptions o;
  o.grid = grid;
  o.solver = "survey";
  o.spine = Spine::clamped;
  o.support = Support::none;
  const bool big = o.grid.nx >= 100;
  const int steps = big ? 4 : 50;
  o.max_iterations = steps;
  auto model = make_model(name, o);
  auto* m = dynamic_cast<SpringModel*>(model.get());
  Pose pose;
  long total = 0;
  const int f0 = m->linear_solver().factorizations();
  for (auto _ : state) {
    try {
      model->pose_free(pose);  // rarely at rest within the budget
      total += pose.iterations;
    } catch (const SolveError&) {
      total += steps;  // the budget ran out (or diverged): that many steps
    }
    state.PauseTiming();
    m->reset();
    state.ResumeTiming();
  }
  state.counters["s_per_step"] =
      benchmark::Counter(double(total), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["dt"] = benchmark::Counter(m->time_step());
  state.counters["factorizations"] = benchmark::Counter(double(m->linear_solver().factorizations() - f0));
  state.counters["steps"] = benchmark::Counter(double(total));
  const bool explicit_step = name == "spring-basic";
  state.SetLabel(std::string(table1(o.grid.nx)) + "; target at 100x100 <= " +
                 (explicit_step ? "5 ms per explicit step" : "50 ms per implicit step") +
                 (explicit_step ? "" : "; a reset() before each run: the first step factorizes"));
}

}  // namespace
}  // namespace pageturn

// Registered by hand so the names are exactly <model>/<nx>x<ny>.
static void register_all() {
  for (const char* name : {"spring-basic", "spring-bend", "spring-dihedral"}) {
    for (auto [nx, ny] : {std::pair{10, 10}, std::pair{16, 24}, std::pair{100, 100}}) {
      const std::string grid = std::to_string(nx) + "x" + std::to_string(ny);
      const pageturn::Grid g{nx, ny};
      benchmark::RegisterBenchmark((std::string(name) + "/" + grid).c_str(),
                                   [name, g](benchmark::State& s) { pageturn::fast_pose(s, name, g); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(nx >= 100 ? 1 : 10);
      benchmark::RegisterBenchmark((std::string(name) + "-survey/" + grid).c_str(),
                                   [name, g](benchmark::State& s) { pageturn::survey_step(s, name, g); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(nx >= 100 ? 1 : 5);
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
