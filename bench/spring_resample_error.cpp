// Run time against error of solving a mass-spring model on a coarser physics
// grid and resampling its poses onto the output grid (models/core/resample.hpp),
// against the model solved on the output grid itself.
//   spring_resample_error [MODEL] [NXxNY] [PXxPY ...]
//   (default spring-dihedral 100x100 26x26 34x34 51x51)
// The scene is bench_springs' drag at four places of a turn: the page at rest on
// the stack, the corner moved to x = 0.95, 0.5, 0 and -0.5 W (y = 0.01 m; not
// timed), from each three warm-started poses 0.01 W further (timed). For each
// physics grid: the median CPU ms of those poses and their Newton iterations
// (beside the target of <= 100 ms per pose at 100x100 and the full grid's own
// figure), and over all of them the RMS and the largest distance of a vertex
// from the full model's, in mm, and the largest at each place (a place far off
// is the other branch of a bistable pose); and the iterations of each place's
// first pose (the first small move after a large one) beside the others'.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "bench/spring_bench.hpp"
#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"

using namespace pageturn;

namespace {

constexpr int kPosesPerPlace = 3;
constexpr double kPlaces[] = {0.95, 0.5, 0.0, -0.5};  // x / W

struct Drag {
  std::vector<Pose> poses;  // the drag poses (after the first lift)
  std::vector<double> ms;   // CPU per drag pose
  std::vector<int> iterations;
  std::string error;
};

Drag drag(const std::string& name, const ModelOptions& o) {
  Drag d;
  std::unique_ptr<PageModel> model;
  try {
    model = make_model(name, o);
  } catch (const InvalidInput& e) {
    d.error = e.what();
    return d;
  }
  const double w = o.sheet.width;
  Pose pose;
  try {
    model->pose_free(pose);
    for (double place : kPlaces) {
      double x = place * w;
      model->pose(Pointer{x, 0.01, Corner::bottom}, pose);
      for (int k = 0; k < kPosesPerPlace; ++k) {
        x -= 0.01 * w;
        const double t0 = bench::cpu_seconds();
        model->pose(Pointer{x, 0.01, Corner::bottom}, pose);
        d.ms.push_back(1e3 * (bench::cpu_seconds() - t0));
        d.iterations.push_back(pose.iterations);
        d.poses.push_back(pose);
      }
    }
  } catch (const SolveError& e) {
    d.error = e.what();
  }
  return d;
}

double median_iterations(const std::vector<int>& it) {
  return bench::median(std::vector<double>(it.begin(), it.end()));
}

/// The iterations of each place's first pose (the first small move after a
/// large one, which has no secant predictor) and the median of the others.
void print_iterations_by_kind(const Drag& d) {
  std::string first;
  std::vector<double> rest;
  for (std::size_t k = 0; k < d.iterations.size(); ++k) {
    if (k % kPosesPerPlace == 0)
      first += (first.empty() ? "" : " / ") + std::to_string(d.iterations[k]);
    else
      rest.push_back(d.iterations[k]);
  }
  std::printf("  %-22s iterations of each place's first pose %s, the others' median %.1f\n", "",
              first.c_str(), bench::median(rest));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "spring-dihedral";
  Grid out{100, 100};
  if (argc > 2 && !bench::parse_grid(argv[2], out, 2, 256)) return 2;
  std::vector<Grid> physics;
  for (int a = 3; a < argc; ++a) {
    Grid g{};
    if (!bench::parse_grid(argv[a], g, 2, 256)) return 2;
    physics.push_back(g);
  }
  if (physics.empty()) physics = {{26, 26}, {34, 34}, {51, 51}};

  ModelOptions o;
  o.grid = out;
  o.physics_grid = out;  // the reference: the output grid itself, not kSpringPhysicsSide
  std::printf("%s, output grid %dx%d, %d poses 0.01 W apart from x = 0.95, 0.5, 0, -0.5 W\n",
              name.c_str(), out.nx, out.ny, kPosesPerPlace);
  const Drag full = drag(name, o);
  const bool reference = full.error.empty();
  if (reference) {
    std::printf(
        "  %-22s %9.1f ms per pose (median), %4.1f iterations   target <= 100 ms at 100x100\n",
        (to_string(out) + " itself").c_str(), bench::median(full.ms),
        median_iterations(full.iterations));
    print_iterations_by_kind(full);
  } else {
    // No reference to measure the error against (spring-basic's first lift at
    // 100x100): the physics grids' times are still printed.
    std::printf("  %dx%d itself: %s\n", out.nx, out.ny, full.error.c_str());
  }
  int failures = 0;
  for (const Grid& g : physics) {
    ModelOptions r = o;
    r.physics_grid = g;
    const Drag d = drag(name, r);
    const std::string label = "physics " + to_string(g);
    if (!d.error.empty()) {
      std::printf("  %-22s %s\n", label.c_str(), d.error.c_str());
      ++failures;
      continue;
    }
    const double med = bench::median(d.ms);
    const char* verdict =
        out.nx >= 100 ? (med <= 100 ? "   target: met" : "   target: missed") : "";
    if (!reference) {
      std::printf("  %-22s %9.1f ms per pose (median), %4.1f iterations%s\n", label.c_str(), med,
                  median_iterations(d.iterations), verdict);
      print_iterations_by_kind(d);
      continue;
    }
    double sum2 = 0, worst = 0;
    long count = 0;
    std::vector<double> place_worst(std::size(kPlaces), 0.0);  // largest distance per place
    for (std::size_t k = 0; k < d.poses.size(); ++k) {
      const auto& a = d.poses[k].vertices;
      const auto& b = full.poses[k].vertices;
      for (std::size_t v = 0; v < a.size(); ++v) {
        const double dx = a[v].x - b[v].x, dy = a[v].y - b[v].y, dz = a[v].z - b[v].z;
        const double d2 = dx * dx + dy * dy + dz * dz, dist = std::sqrt(d2);
        sum2 += d2;
        worst = std::max(worst, dist);
        double& pw = place_worst[k / kPosesPerPlace];
        pw = std::max(pw, dist);
        ++count;
      }
    }
    std::printf(
        "  %-22s %9.1f ms per pose (median), %4.1f iterations, %5.1fx faster; "
        "from the %dx%d poses: RMS %.3f mm, largest %.3f mm%s\n",
        label.c_str(), med, median_iterations(d.iterations), bench::median(full.ms) / med, out.nx,
        out.ny, 1e3 * std::sqrt(sum2 / double(std::max(1L, count))), 1e3 * worst, verdict);
    // A place far off is the other branch of a bistable pose (the page's upper
    // part flopped over on one grid and not on the other), not resampling error.
    std::printf(
        "                         largest distance at x = 0.95 / 0.5 / 0 / -0.5 W: %.1f / %.1f / "
        "%.1f / %.1f mm\n",
        1e3 * place_worst[0], 1e3 * place_worst[1], 1e3 * place_worst[2], 1e3 * place_worst[3]);
    print_iterations_by_kind(d);
  }
  if (!reference) return 1;
  return failures == 0 ? 0 : 1;
}
