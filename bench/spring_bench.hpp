#pragma once
/// @file What the mass-spring benchmarks and tools (bench_springs,
/// spring_resample_error, tools/spring_step_costs) share: process CPU time, the
/// median, the scene of the survey integrators' runs, and the command line's
/// grid and model.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/core/resample.hpp"
#include "models/registry.hpp"
#include "models/springs/spring_model.hpp"

namespace pageturn::bench {
using namespace pageturn::springs;

/// CPU time of the process, s (CHOLMOD runs on the calling thread, so other
/// processes on the machine affect it little).
inline double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

/// The median of @p v (0 when empty).
inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// The survey integrator's run: the clamped cantilever (no support) falling
/// from flat under gravity, @p steps time steps at most.
inline ModelOptions survey_fall(Grid grid, int steps) {
  ModelOptions o;
  o.grid = grid;
  o.physics_grid = grid;  // the sheet itself (bench_springs may set another)
  o.solver = "survey";
  o.spine = Spine::clamped;
  o.support = Support::none;
  o.max_iterations = steps;
  return o;
}

/// Parses "NXxNY" into @p g, each side in [lo, hi]; false (and a line on
/// stderr) if it is not one.
inline bool parse_grid(const char* text, Grid& g, int lo, int hi) {
  Grid parsed{};
  char tail = 0;
  if (std::sscanf(text, "%dx%d%c", &parsed.nx, &parsed.ny, &tail) != 2 || parsed.nx < lo ||
      parsed.ny < lo || parsed.nx > hi || parsed.ny > hi) {
    std::fprintf(stderr, "bad grid '%s' (want NXxNY, %d..%d each)\n", text, lo, hi);
    return false;
  }
  g = parsed;
  return true;
}

/// The SpringModel that is solved: @p m itself, or the inner model of a
/// ResampledModel (ModelOptions::physics_grid); null for other models.
inline SpringModel* solved_spring_model(PageModel& m) {
  if (auto* r = dynamic_cast<ResampledModel*>(&m)) return dynamic_cast<SpringModel*>(&r->inner());
  return dynamic_cast<SpringModel*>(&m);
}

/// The mass-spring model @p name with options @p o, and @p spring the
/// SpringModel it solves with (solved_spring_model); null (and a line on
/// stderr) for bad options or another model.
inline std::unique_ptr<PageModel> make_spring_model(const std::string& name, const ModelOptions& o,
                                                    SpringModel*& spring) {
  std::unique_ptr<PageModel> model;
  try {
    model = make_model(name, o);
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return nullptr;
  }
  spring = solved_spring_model(*model);
  if (spring == nullptr) {
    std::fprintf(stderr, "%s is not a mass-spring model\n", name.c_str());
    return nullptr;
  }
  return model;
}

/// "NXxNY", or "NXxNY@PXxPY" when solved on a physics grid (bench case names).
inline std::string grid_name(const ModelOptions& o) {
  std::string s = to_string(o.grid);
  if (o.physics_grid) {
    s += '@';
    s += to_string(*o.physics_grid);
  }
  return s;
}

}  // namespace pageturn::bench
