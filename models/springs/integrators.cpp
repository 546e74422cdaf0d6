// The survey integrators of the mass-spring models, run until the sheet is at
// rest: the loop drives the corner and watches for rest and divergence; the
// steps themselves are models/solvers/steppers.hpp's.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "models/core/mesh.hpp"
#include "models/solvers/steppers.hpp"
#include "models/springs/calibration.hpp"
#include "models/springs/spring_model.hpp"

namespace pageturn::springs {

int SpringModel::integrate(SpringSystem& sys, bool held, const Vec3& from, const Vec3& to) {
  const double dt = dt_;
  const auto& parts = sys.parts();
  // How exactly a time step's linear system is solved (preconditioned CG on
  // the factor of an earlier step's matrix, sparse_solver.hpp), in the units
  // that decide whether the sheet is at rest: a residual force below
  // step_force = 0.1 tol of the lightest vertex's weight (the tolerance of
  // Newmark's Newton iteration of a step). BDF2's system is an impulse balance
  // (⅔Δh × forces): its residual must be below ⅔Δh step_force, so that the step
  // is that of the exact solve under a force perturbation ten times smaller
  // than what counts as at rest. A tighter target only costs CG iterations,
  // each a back-substitution with the factor.
  double min_weight = std::numeric_limits<double>::infinity();
  for (int v : sys.free_vertices())
    min_weight = std::min(min_weight, parts.mass[v] * parts.gravity);
  const double step_force = std::max(0.1 * tol_, 1e-9) * min_weight;
  solver_.tolerance = 1e-12;
  solver_.absolute_tolerance = (2 * dt / 3) * step_force;
  // Then refactorize: past 10, more CG iterations on a stale factor cost a
  // step more than a fresh factor does.
  solver_.max_cg_iterations = 10;
  const Eigen::VectorXd& m = sys.mass_dofs();
  // Corner ramp: along the path at constant speed in arc length (sampled; the
  // path's parameter is not arc length: the heuristic height rises steeply at
  // the edge of the page, so equal steps of it put most of the lift in the
  // first step), at integrator_settings_.corner_speed.
  // The samples are even in u, t = u² (3 − 2u): the path leaves a corner at
  // rest along the height heuristic's z ~ √(distance) (and may arrive at one),
  // so its arc length grows as √t at an end, and as u there: interpolating
  // the arc length linearly within a sample then puts the corner where a
  // step's length puts it, however small the step (linear in t, a step of
  // 1e-8 s moved the corner 1e3 times its length, at 575 m/s).
  int ramp = 0;
  constexpr int kPathSamples = 256;
  const auto path_t = [](double u) { return u * u * (3 - 2 * u); };
  std::vector<double> path_length(kPathSamples + 1, 0.0);  // cumulative, at u = k / kPathSamples
  if (held) {
    double len = 0;
    Vec3 prev = from;
    for (int k = 1; k <= kPathSamples; ++k) {
      const Vec3 q = corner_on_path(from, to, path_t(double(k) / kPathSamples));
      len += norm(q - prev);
      path_length[k] = len;
      prev = q;
    }
    // At most one grid spacing per step: a step cannot follow a corner that
    // jumps past its neighbours (at 100×100 and Δh = 20 ms, 0.5 m/s is 7
    // spacings per step, and BDF2's first step stretches springs far past the
    // strain bound). Coarser grids (spacing ≥ 1 cm at 20 ms, ≥ 2.5 mm at 5 ms)
    // keep 0.5 m/s.
    const Spacing h = grid_spacing(sheet(), grid());
    const double speed = std::min(integrator_settings_.corner_speed, std::min(h.hx, h.hy) / dt);
    ramp = static_cast<int>(std::ceil(len / speed / dt));
  }
  const double ke_cap = 10.0 * weight_ * (sheet().width + sheet().height);
  const double e_eps = 1e-9 * weight_ * sheet().width;
  Eigen::VectorXd g;
  double em_prev = std::numeric_limits<double>::infinity();
  int rising = 0;
  const std::vector<int>& fv = sys.free_vertices();
  auto speed_max = [&]() {
    double s = 0;
    for (int v : fv) s = std::max(s, v_.segment<3>(3 * v).lpNorm<Eigen::Infinity>());
    return s;
  };
  auto move_corner = [&](int n) {
    if (!held) return;
    const double s = ramp > 0 ? std::min(1.0, double(n) / ramp) : 1.0;
    double t = 1.0;
    if (s < 1.0) {
      // The path parameter t at which the arc length is s times the whole.
      const double target = s * path_length.back();
      const auto k = std::lower_bound(path_length.begin() + 1, path_length.end(), target) -
                     path_length.begin();
      const double l0 = path_length[k - 1], l1 = path_length[k];
      t = path_t((double(k - 1) + (l1 > l0 ? (target - l0) / (l1 - l0) : 1.0)) / kPathSamples);
    }
    const Vec3 c = t >= 1.0 ? to : corner_on_path(from, to, t);
    const Eigen::Vector3d old = x_.segment<3>(3 * corner_);
    set_corner(true, c);
    v_.segment<3>(3 * corner_) = (x_.segment<3>(3 * corner_) - old) / dt;
  };
  solvers::StepContext ctx{sys,         x_,
                           v_,          solver_,
                           dt,          tol_,
                           step_force,  integrator_settings_.bdf2_contact_band,
                           move_corner, [this](const std::string& why) { fail(why); }};
  const std::unique_ptr<solvers::Stepper> stepper = solvers::make_stepper(integrator_, ctx);
  auto last_report = std::chrono::steady_clock::now();
  for (int n = 1; n <= budget_; ++n) {
    const double e = sys.gradient(x_, g);
    if (!std::isfinite(e) || !g.allFinite()) fail("non-finite energy or force");
    if (n > ramp) {
      if (held) v_.segment<3>(3 * corner_).setZero();
      if (sys.relative_residual(g) <= tol_ && speed_max() <= tol_) return n - 1;
      const double em = e + 0.5 * v_.dot(m.cwiseProduct(v_));
      rising = em > em_prev + e_eps ? rising + 1 : 0;
      em_prev = em;
      if (rising >= 50) fail("mechanical energy grew for 50 steps at rest");
    }
    stepper->step(n, g);
    if (!x_.allFinite() || !v_.allFinite())
      fail("non-finite state after step " + std::to_string(n));
    const double strain = sys.max_strain(x_);
    if (strain > parts.strain_bound)
      fail("strain " + std::to_string(strain) + " past the bound " +
           std::to_string(parts.strain_bound) + " at step " + std::to_string(n));
    const double ke = 0.5 * v_.dot(m.cwiseProduct(v_));
    if (ke > ke_cap) fail("kinetic energy past its bound at step " + std::to_string(n));
    if (step_observer_) step_observer_();
    // Progress of a long run: the first report after 1,024 steps, then at most
    // one per progress_seconds_ (the clock is read once per 1,024 steps).
    if (progress_ && (n & 1023) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (n == 1024 ||
          std::chrono::duration<double>(now - last_report).count() >= progress_seconds_) {
        last_report = now;
        sys.gradient(x_, g);
        progress_(Progress{n, budget_, sys.relative_residual(g), speed_max()});
      }
    }
  }
  // Where it got to: a tension-only sheet (spring-bend) creeps towards rest on
  // the time scale of its bending stiffness alone, its speed long below the
  // tolerance while the residual falls slowly.
  sys.gradient(x_, g);
  char msg[256];
  std::snprintf(msg, sizeof msg,
                "not at rest to tolerance %g after %d steps of %g s (residual force %.3g of a "
                "vertex's weight, speed %.3g m/s)",
                tol_, budget_, dt, sys.relative_residual(g), speed_max());
  fail(msg);
}

}  // namespace pageturn::springs
