// Time per pose of the four geometric models, beside the survey's Table 1
// (Java, 2.8 GHz Pentium 4) and the project's targets (docs/architecture.md,
// "Targets").
//
//   build/release/bench/bench_geometric --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
//
// Counters: `vs_survey` = survey time / our time (how many times faster);
// `vs_target` = target time / our time (≥ 1 meets the target at 100×100; the
// targets are for 100×100 and are shown on the other grids for scale only).
//
// On a shared machine wall and CPU times are noisy; instruction counts are not.
// `--poses MODEL NX NY N [turn|drag]` runs N poses over the turn path (or over
// pageturn_load's drag, which reaches the cone's unreachable region) and exits,
// for callgrind: instructions per pose = (Ir(N) − Ir(0)) / N, e.g.
//   valgrind --tool=callgrind build/release/bench/bench_geometric --poses cone 100 100 300
//   valgrind --tool=callgrind build/release/bench/bench_geometric --poses cone 100 100 0

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "models/core/model.hpp"
#include "models/core/resample.hpp"
#include "models/registry.hpp"

namespace {

using namespace pageturn;

struct Figures {
  const char* model;
  double survey_10;   // s per pose at 10×10 (Table 1)
  double survey_100;  // s per pose at 100×100
  double target_100;  // s per pose at 100×100 (docs/architecture.md, "Targets")
};

constexpr Figures kFigures[] = {
    {"peel2d", 5e-5, 5e-5, 0.05e-6},
    {"peel3d", 0.016, 5.96, 200e-6},
    {"cylinder", 0.001, 0.31, 30e-6},
    {"cone", 0.016, 6.44, 300e-6},
};

/// A turn of the bottom corner like the survey's: the corner moved along an arc
/// from rest to the far side, lifted a little on the way, 199 in-betweens.
std::vector<Pointer> turn_path(const Sheet& s) {
  std::vector<Pointer> path;
  for (int k = 0; k <= 198; ++k) {
    const double t = k / 198.0;
    path.push_back({s.width * (1 - 2 * t), 0.15 * s.width * 4 * t * (1 - t), Corner::bottom});
  }
  return path;
}

/// The load generator's drag (bench/load.cpp, Reader::send_grab): the corner from
/// the outer edge past the spine, its height waving, reader by reader.
std::vector<Pointer> drag_path() {
  std::vector<Pointer> path;
  for (int reader = 0; reader < 4; ++reader)
    for (int seq = 0; seq < 240; ++seq) {
      const double t = seq / 240.0;
      path.push_back(
          {0.149 - 0.25 * t, 0.02 + 0.03 * std::sin(6.283 * t + reader), Corner::bottom});
    }
  return path;
}

void pose_benchmark(benchmark::State& state, const Figures& f, Grid grid) {
  ModelOptions o;
  o.grid = grid;
  auto model = make_model(f.model, o);
  const auto path = turn_path(o.sheet);
  Pose pose;
  model->pose(path[0], pose);  // warm the buffers
  std::size_t k = 0;
  for (auto _ : state) {
    model->pose(path[k], pose);
    benchmark::DoNotOptimize(pose.vertices.data());
    benchmark::DoNotOptimize(pose.polygons.data());
    benchmark::ClobberMemory();
    if (++k == path.size()) k = 0;
  }
  // Table 1 has 10×10 and 100×100; other grids are compared with 100×100.
  const double survey = grid.nx == 10 && grid.ny == 10 ? f.survey_10 : f.survey_100;
  state.counters["vs_survey"] =
      benchmark::Counter(survey, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["vs_target"] =
      benchmark::Counter(f.target_100, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel("survey " + std::to_string(survey * 1e6) + " us/pose; target(100x100) " +
                 std::to_string(f.target_100 * 1e6) + " us");
}

/// Resampling one pose onto another grid (models/core/resample.hpp): what the server
/// adds to a cached pose served at the session's grid, and ResampledModel to a
/// pose solved on a physics grid. A cone pose on @p from, onto @p to.
void resample_benchmark(benchmark::State& state, Grid from, Grid to) {
  ModelOptions o;
  o.grid = from;
  Pose pose;
  make_model("cone", o)->pose(turn_path(o.sheet)[40], pose);
  GridResampler r(from, to);
  std::vector<Vec3> out;
  for (auto _ : state) {
    r.resample(pose.vertices, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel("target: small against the pose it resamples (cone 100x100 <= 300 us)");
}

int register_all() {
  for (auto [from, to] :
       {std::pair{Grid{9, 13}, Grid{16, 24}}, std::pair{Grid{9, 13}, Grid{40, 60}},
        std::pair{Grid{26, 26}, Grid{100, 100}}}) {
    benchmark::RegisterBenchmark(("resample/" + to_string(to) + "@" + to_string(from)).c_str(),
                                 resample_benchmark, from, to);
  }
  for (const Figures& f : kFigures) {
    const std::string name = f.model;
    if (name == "peel2d") {
      benchmark::RegisterBenchmark("peel2d/-", pose_benchmark, f, Grid{16, 24});
      continue;
    }
    for (const Grid g : {Grid{10, 10}, Grid{16, 24}, Grid{100, 100}}) {
      benchmark::RegisterBenchmark(
          (name + "/" + std::to_string(g.nx) + "x" + std::to_string(g.ny)).c_str(), pose_benchmark,
          f, g);
    }
  }
  return 0;
}

/// The --poses mode: N poses of MODEL on an NX×NY grid over turn_path.
int run_poses(int argc, char** argv) {
  const std::string_view which = argc == 7 ? argv[6] : "turn";
  if ((argc != 6 && argc != 7) || (which != "turn" && which != "drag")) {
    std::fprintf(stderr, "usage: %s --poses MODEL NX NY N [turn|drag]\n", argv[0]);
    return 2;
  }
  ModelOptions o;
  o.grid = Grid{std::atoi(argv[3]), std::atoi(argv[4])};
  const long n = std::atol(argv[5]);
  auto model = make_model(argv[2], o);
  const auto path = which == "drag" ? drag_path() : turn_path(o.sheet);
  Pose pose;
  model->pose(path[0], pose);  // warm the buffers
  double sum = 0;              // keeps the poses observable
  for (long k = 0; k < n; ++k) {
    model->pose(path[static_cast<std::size_t>(k) % path.size()], pose);
    sum += pose.vertices.empty() ? pose.polygons.back().points[0].x : pose.vertices.back().z;
  }
  std::printf("%ld poses of %s, checksum %.17g\n", n, argv[2], sum);
  return 0;
}

const int kRegistered = register_all();

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string_view(argv[1]) == "--poses") {
    try {
      return run_poses(argc, argv);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
