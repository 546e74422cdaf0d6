// fem-shell per pose and per solver iteration, beside the survey's Table 1
// (Java, 2.8 GHz Pentium 4: 6.1 s per iteration × ~500 iterations per posture at
// 10×10; 100×100 "infeasible") and the project's targets (docs/architecture.md,
// "Targets": ≤ 50 ms per pose at 10×10, ≤ 10 s at 100×100).
//
//   build/release/bench/bench_fem --benchmark_repetitions=3
//       --benchmark_report_aggregates_only=true
//   build/release/bench/bench_fem --benchmark_filter='fem-shell/10x10'
//
// One benchmark iteration is one pose of a 20-posture turn (the survey's "20
// in-betweens"; 5 or 2 at the large grids, see register_all), the bottom corner driven along the
// same arc as bench_geometric, each pose warm-started from the previous one as in the turn cache's
// sweep; the turn repeats from the flat page. Counters:
//   iterations_per_pose  Newton iterations (fast) or Newmark steps (survey)
//   s_per_iteration      time per pose / iterations_per_pose
//   vs_survey            survey's seconds per pose / ours (how many times faster;
//                        10×10 only: Table 1 has no 100×100 FEM figure)
//   vs_target            target per pose / ours (≥ 1 meets the target)
// @note The 100×100 grid is sampled from a 16 × 16-element mesh (models/shell/mesh.hpp,
// kMaxElementsPerSide); 20×30 is 10 × 15 elements, 10×10 is 5 × 5.

#include <benchmark/benchmark.h>

#include <chrono>
#include <string>
#include <vector>

#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "models/shell/fem_shell.hpp"

using namespace pageturn::shell;

namespace {

using namespace pageturn;

constexpr double kSurveyPerIteration10 = 6.1;  // s (Table 1, 10×10)
constexpr double kSurveyIterations10 = 500;
constexpr int kPostures = 20;

/// A turn with @p postures steps (postures + 1 poses, the first at rest).
std::vector<Pointer> turn_path(const Sheet& s, int postures) {
  std::vector<Pointer> path;
  for (int k = 0; k <= postures; ++k) {
    const double t = static_cast<double>(k) / postures;
    path.push_back({s.width * (1 - 2 * t), 0.15 * s.width * 4 * t * (1 - t), Corner::bottom});
  }
  return path;
}

void pose_benchmark(benchmark::State& state, const std::string& solver, Grid grid, int postures) {
  ModelOptions o;
  o.grid = grid;
  o.solver = solver;
  auto model = make_model("fem-shell", o);
  const auto path = turn_path(o.sheet, postures);
  Pose pose;
  std::size_t k = 0;
  double iterations = 0, poses = 0, failures = 0;
  for (auto _ : state) {
    try {
      model->pose(path[k], pose);
      iterations += pose.iterations;
    } catch (const SolveError&) {
      ++failures;  // reported and reset; counted, never hidden
    }
    ++poses;
    benchmark::DoNotOptimize(pose.vertices.data());
    benchmark::ClobberMemory();
    if (++k == path.size()) {
      k = 0;
      static_cast<FemShell*>(model.get())->reset();
    }
  }
  const double per_pose_iterations = iterations / std::max(1.0, poses - failures);
  state.counters["iterations_per_pose"] = per_pose_iterations;
  state.counters["failed_poses"] = failures;
  // Per-iteration time: elapsed time / all solver iterations (an inverted rate).
  state.counters["s_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  const bool survey_grid = grid.nx == 10 && grid.ny == 10;
  const double survey_pose = kSurveyPerIteration10 * kSurveyIterations10;
  const double target = grid.nx * grid.ny >= 100 * 100 ? 10.0 : 0.050;
  if (survey_grid)
    state.counters["vs_survey"] =
        benchmark::Counter(survey_pose, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["vs_target"] =
      benchmark::Counter(target, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(
      std::string("survey ") +
      (survey_grid ? "6.1 s/iteration x 500 = 3050 s/pose" : "infeasible/not in Table 1") +
      "; target " + (target >= 1 ? "10 s" : "50 ms") + "/pose" +
      (target >= 1 ? "" : " (the 10x10 target, for scale)"));
}

int register_all() {
  struct Case {
    const char* name;
    const char* solver;
    Grid grid;
    int postures;  // of the turn; one benchmark iteration per pose, a whole turn
  };
  const Case cases[] = {
      {"fem-shell/10x10", "fast", {10, 10}, kPostures},
      {"fem-shell/20x30", "fast", {20, 30}, kPostures},
      // Fewer, larger in-betweens where a whole 20-posture turn takes minutes (each
      // pose then has further to go: an upper bound on the 20-posture figure).
      {"fem-shell/100x100", "fast", {100, 100}, 5},
      {"fem-shell-survey/10x10", "survey", {10, 10}, kPostures},
      {"fem-shell-survey/20x30", "survey", {20, 30}, 5},
      {"fem-shell-survey/100x100", "survey", {100, 100}, 2},
  };
  for (const Case& c : cases) {
    benchmark::RegisterBenchmark(c.name, pose_benchmark, std::string(c.solver), c.grid, c.postures)
        ->Iterations(c.postures + 1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  return 0;
}

const int registered = register_all();

}  // namespace

BENCHMARK_MAIN();
