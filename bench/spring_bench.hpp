#pragma once
/// @file What the mass-spring benchmarks (bench_springs, spring_step_costs)
/// share: process CPU time, the median, and the scene of the survey
/// integrators' runs.
#include <algorithm>
#include <ctime>
#include <vector>

#include "models/model.hpp"

namespace pageturn::bench {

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
  o.solver = "survey";
  o.spine = Spine::clamped;
  o.support = Support::none;
  o.max_iterations = steps;
  return o;
}

}  // namespace pageturn::bench
