#include "models/springs/spring_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "models/solvers/elastica.hpp"
#include "models/core/error.hpp"
#include "models/core/mesh.hpp"
#include "models/core/pointer.hpp"
#include "models/springs/calibration.hpp"

namespace pageturn::springs {

namespace {

/// Corner speed of the integrators' drive, m/s (a brisk page turn).
constexpr double kCornerSpeed = 0.5;
/// BDF2's contact band (SpringSystem::set_contact_band): a hundredth of a
/// paper's thickness, m.
constexpr double kBdf2ContactBand = 1e-6;
/// The static solver's direct attempt (solve_static): for corner moves up to
/// kDirectMove·W from a warm pose, at most kDirectBudget Newton iterations.
/// 40 since Newton backtracks a refused step (backtrack()); with 12 before,
/// most of spring-bend's 0.01 W drag poses spent the 12 and then took the
/// softened path. The drag's 30 poses (scratch driver, CPU s, Newton
/// iterations), backtracking with 12 → with 40: 10×10 0.71 → 0.39 s, 1,104 →
/// 712; 16×24 3.0 → 1.6 s, 738 → 514; 26×26 7.3 → 3.6 s, 848 → 526 (without
/// backtracking, 12: 2.1, 7.1 and 13.3 s).
constexpr double kDirectMove = 0.05;
constexpr int kDirectBudget = 40;
/// Halvings of a refused Newton step tried before μ is raised (backtrack()).
constexpr int kBacktrackSteps = 12;
/// The direct attempt's reach for a sheet whose energy is smooth
/// (SpringSystem::energy_is_smooth: spring-basic, spring-dihedral), below
/// kCoarseLiftVertices: moves up to kDirectMoveSmooth·W (with kDirectBudget
/// iterations; their 40 since 9fc9738, spring-bend's since 48d67ac). Measured
/// on the 16×24 drag across the page in 0.073 W steps (test SmoothSpringDrag; the
/// precompute's lattice points are ~0.09 W apart): with 0.05 W / 12 every pose
/// took the softened path below, spring-dihedral 120.1 Newton iterations per
/// pose, and spring-basic lost the pose at x = −0.136 m (now walked, below);
/// with 0.15 W / 40, 86.6 and 85.3. The demo's 9×13 precompute (bench/
/// cache_accuracy, 24x6, the short reach as on dc20951 against this):
/// spring-dihedral 14.5 → 6.5 s, spring-basic 15.2 → 7.6 s, the table as
/// accurate or more (RMS error against direct solves 4.08 → 2.44 mm, 41.6 →
/// 41.3 mm). A budget of 400 was faster still (7.0 / 2.5 s) but
/// let Newton's trust region march across the flop of the page's upper part
/// late in the turn, landing on one branch or the other from line to line:
/// spring-dihedral's RMS error rose to 15.2 mm, its flop cells from 5 to 12;
/// with 40 those poses take the softened path as before. spring-bend's kinked
/// energy needs the short reach: its direct Newton converged on none of a
/// 1 cm-step drag's mid-page poses in 40 iterations (46% more iterations in
/// all than with 0.05 W / 12; before backtracking).
constexpr double kDirectMoveSmooth = 0.15;
/// Newton iterations per kStaticSubstep of the corner walked at the physical
/// stiffness (solve_static: a smooth sheet's fallback when the softened path
/// fails; a flop of the page's upper part there takes up to ~500).
constexpr int kWalkBudget = 400;
/// The direct attempt's budget on grids of at least kCoarseLiftVertices: at
/// 100×100 the lift-off line of the contacts moves ~6 columns per 0.01 W
/// pointer step and the direct attempt needs 10–17 iterations; with 12 most
/// poses fell back to the coarse lift (another 20–45), spring-dihedral's drag
/// 16.3 → 7.95 s median per pose with 30.
constexpr int kDirectBudgetFine = 30;
/// coarse_lift(): grids of at least kCoarseLiftVertices vertices solve a large
/// move on a grid kCoarseFactor times coarser first.
constexpr int kCoarseLiftVertices = 2500;
/// 2: at 100×100 a 51×51 coarse model, which has a 26×26 one of its own (it
/// has 2,601 vertices), so nested iteration over three grids. 4 rather than 8
/// had taken spring-dihedral's 100×100 drag from 24.6 to 19 iterations per
/// pose; 2 rather than 4, with the coarse change as the start
/// (coarse_change_predictor; scratch driver, 5 poses of 0.01 W after the first
/// lift, the two libraries one after the other): 41 → 31 iterations, 30.7 →
/// 21.8 s CPU in all, the first lift 22 → 9 iterations; spring-bend's 4 poses
/// 315 → 265 iterations, 120 → 124 s (its kinked Newton, not the start, sets
/// its cost); at 50×50 the same within noise. bench_springs
/// spring-dihedral/100x100, the two alternating twice: 3.40 / 3.19 → 3.06 / 2.79 s
/// median per pose, 8.2 → 6.2 iterations, 28 → 21 factorizations (each coarse
/// pose costs more, each iteration ~15% more in all).
constexpr int kCoarseFactor = 2;
/// Newton iterations per pose of the coarse model (coarse_pose).
constexpr int kCoarseBudget = 400;
/// Newton iterations for a cold free sheet from free_start() (solve_static);
/// past them, the continuation from flat. spring-basic's cantilever takes
/// 170–360 at 16×24 (its energy is quartic near flat: Newton crawls there).
constexpr int kFreeStartBudget = 1000;
/// The fast solver's default budget of Newton iterations per pose. 3000, not
/// 2000: the stability sweep's one lost jump (spring-dihedral, 16×24, E ×0.1,
/// x = 0.12 → −0.05 m) converges in 2,796 (the softened path fails at its last
/// stage after 1,228, the walk at the physical stiffness takes the rest), and
/// spring-bend's jumps took up to 1,900 of 2,000. What it costs: a pose that
/// does not converge is reported after 1.5× the time.
constexpr int kNewtonBudget = 3000;
/// Largest corner move per continuation substep of the static solver, in W.
constexpr double kStaticSubstep = 0.1;

std::string check_options(const ModelOptions& o) {
  if (o.solver != "fast" && o.solver != "survey")
    fail_input("solver must be 'fast' or 'survey', got '" + o.solver + "'");
  if (!std::isfinite(o.time_step) || o.time_step < 0 || o.time_step > 1.0)
    fail_input("time step must be in (0, 1] s (0 for the default), got " +
               std::to_string(o.time_step));
  if (!std::isfinite(o.tolerance) || o.tolerance < 0 || o.tolerance >= 1.0)
    fail_input("tolerance must be in (0, 1) (0 for the default), got " +
               std::to_string(o.tolerance));
  if (o.max_iterations < 0 || o.max_iterations > 100'000'000)
    fail_input("max iterations must be in [1, 1e8] (0 for the default)");
  if (!std::isfinite(o.stiffness_scale) || o.stiffness_scale < 1e-3 || o.stiffness_scale > 1e3)
    fail_input("stiffness scale must be in [1e-3, 1e3], got " +
               std::to_string(o.stiffness_scale));
  return o.paper;
}

}  // namespace

SpringModel::SpringModel(const ModelOptions& options, Integrator survey)
    : PageModel(options),
      integrator_(survey),
      stock_(scaled_stock(paper_stock(check_options(options)), options.stiffness_scale)) {}

void SpringModel::init(SpringParts parts, double default_survey_dt) {
  const ModelOptions& o = options();
  const int nx = grid().nx, ny = grid().ny;
  parts.support = o.support == Support::stack;
  if (parts.support_stiffness <= 0) {
    // k_c: the stiffest stretch-type spring (see spring_system.hpp for why).
    for (const auto& s : parts.springs)
      if (s.law != SpringLaw::arc_bend) parts.support_stiffness = std::max(parts.support_stiffness, s.k);
    if (parts.support_stiffness <= 0) parts.support_stiffness = stock_.membrane_stiffness();
  }
  weight_ = 0;
  for (double m : parts.mass) weight_ += m * parts.gravity;

  std::vector<char> fixed(parts.vertex_count, 0);
  const int cols = (o.spine == Spine::clamped && !parts.ghost_clamp) ? 2 : 1;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < std::min(cols, nx); ++i) fixed[j * nx + i] = 1;
  for (int v = nx * ny; v < parts.vertex_count; ++v) fixed[v] = 1;
  corner_ = nx - 1;  // (nx − 1, 0), bottom-corner frame
  std::vector<char> held = fixed;
  held[corner_] = 1;
  free_ = std::make_unique<SpringSystem>(parts, fixed);
  held_ = std::make_unique<SpringSystem>(std::move(parts), held);

  const auto rest = rest_positions(sheet(), grid());
  rest_.resize(3 * free_->vertex_count());
  for (int v = 0; v < nx * ny; ++v) rest_.segment<3>(3 * v) << rest[v].x, rest[v].y, rest[v].z;
  const auto& ghosts = free_->parts().ghosts;
  for (std::size_t k = 0; k < ghosts.size(); ++k) rest_.segment<3>(3 * (nx * ny + k)) = ghosts[k];

  survey_ = o.solver == "survey";
  tol_ = o.tolerance > 0 ? o.tolerance : (survey_ ? 1e-3 : 1e-2);
  if (o.time_step > 0) {
    dt_ = o.time_step;
  } else if (integrator_ == Integrator::explicit_euler) {
    // Symplectic Euler is stable for dt < 2/ω_max; the Gershgorin bound
    // λ_G ≥ ω_max² gives dt = 1/√λ_G ≤ half that, and absolute damping c/m
    // needs dt < 2m/c, kept at a quarter.
    const double lam = free_->frequency_bound_squared(rest_);
    double dt = 1.0 / std::sqrt(lam);
    const auto& p = free_->parts();
    for (int v = 0; v < nx * ny; ++v)
      if (p.absolute_damping[v] > 0) dt = std::min(dt, 0.5 * p.mass[v] / p.absolute_damping[v]);
    dt_ = dt;
  } else {
    dt_ = default_survey_dt;
  }
  if (o.max_iterations > 0) {
    budget_ = o.max_iterations;
  } else if (!survey_) {
    budget_ = kNewtonBudget;
  } else {
    budget_ = integrator_ == Integrator::explicit_euler ? 2'000'000 : 50'000;
  }
  reset();
}

SpringParts SpringModel::lumped_parts(double damping_ratio) const {
  const Grid& g = grid();
  const double w1 = fundamental_frequency(stock_, sheet());
  SpringParts parts;
  parts.vertex_count = g.vertex_count();
  parts.mass.resize(parts.vertex_count);
  parts.absolute_damping.resize(parts.vertex_count);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const int v = j * g.nx + i;
      parts.mass[v] = vertex_mass(stock_, sheet(), g, i, j);
      parts.absolute_damping[v] = 2.0 * damping_ratio * w1 * parts.mass[v];
    }
  return parts;
}

void SpringModel::reset() {
  x_ = rest_;
  v_ = Eigen::VectorXd::Zero(rest_.size());
  x_good_ = x_;
  v_good_ = v_;
  gravity_level_ = gravity_level_good_ = 0;
  last_move_.setZero();
  solver_.invalidate();
  coarse_target_.reset();
  if (coarse_) coarse_->reset();
}

void SpringModel::set_edge_load(double newtons) {
  if (!std::isfinite(newtons) || newtons < 0) fail_input("an edge load must be finite and >= 0 N");
  const Grid& g = grid();
  std::vector<double> load;
  if (newtons > 0) {
    // A line load along the free edge (column nx − 1), lumped by the
    // trapezoidal rule: the edge's ny − 1 segments each carry P/(ny − 1), half
    // to each end.
    load.assign(free_->vertex_count(), 0.0);
    for (int j = 0; j < g.ny; ++j)
      load[j * g.nx + g.nx - 1] = newtons / (g.ny - 1) * ((j == 0 || j == g.ny - 1) ? 0.5 : 1.0);
  }
  free_->set_dead_load(load);
  held_->set_dead_load(std::move(load));
  weight_ += newtons - edge_load_;  // the sheet's weight and its load (divergence bounds)
  edge_load_ = newtons;
  reset();
}

std::string SpringModel::solver() const {
  if (!survey_) return "newton";
  switch (integrator_) {
    case Integrator::explicit_euler: return "explicit-euler";
    case Integrator::bdf2: return "bdf2";
    case Integrator::newmark: return "newmark";
  }
  return "survey";
}

void SpringModel::fail(const std::string& why) {
  x_ = x_good_;
  v_ = v_good_;
  gravity_level_ = gravity_level_good_;
  last_move_.setZero();
  for (auto* sys : {held_.get(), free_.get()}) {
    sys->set_gravity_scale(1.0);
    sys->set_membrane_scale(1.0);
  }
  solver_.invalidate();
  throw SolveError(std::string(name()) + " (" + solver() + "): " + why +
                   "; the model was reset to its last valid pose");
}

Vec3 SpringModel::corner_on_path(const Vec3& from, const Vec3& to, double t) const {
  const double w = sheet().width;
  auto heuristic = [&](double x, double y) {
    const Vec2 c = constrain_corner(sheet(), {x, y});
    return corner_height(w, norm(c));
  };
  const Vec2 p{from.x + t * (to.x - from.x), from.y + t * (to.y - from.y)};
  const Vec2 c = constrain_corner(sheet(), p);
  // Keep the start's and the end's offsets from the heuristic height, blended.
  const double off0 = from.z - heuristic(from.x, from.y);
  const double off1 = to.z - heuristic(to.x, to.y);
  return {c.x, c.y, corner_height(w, norm(c)) + (1 - t) * off0 + t * off1};
}

void SpringModel::set_corner(bool held, const Vec3& p) {
  if (!held) return;
  x_.segment<3>(3 * corner_) << p.x, p.y, p.z;
}

void SpringModel::pose_bottom(const Target& target, Pose& out) { run(true, target.position, out); }

void SpringModel::pose_free(Pose& out) {
  run(false, Vec3{}, out);
  const Eigen::Vector3d c = x_.segment<3>(3 * corner_);
  describe_free_corner({c.x(), c.y(), c.z()}, out);
}

void SpringModel::run(bool held, const Vec3& target, Pose& out) {
  if (held && !finite(target)) fail_input("target must be finite");
  const Eigen::Vector3d c = x_.segment<3>(3 * corner_);
  const Vec3 from{c.x(), c.y(), c.z()};
  SpringSystem& sys = held ? *held_ : *free_;
  const int iterations = survey_ ? integrate(sys, held, from, target)
                                 : solve_static(sys, held, from, target);
  if (!x_.allFinite() || !v_.allFinite()) fail("non-finite state");
  if (survey_) gravity_level_ = 1.0;
  x_good_ = x_;
  v_good_ = v_;
  gravity_level_good_ = gravity_level_;
  fill(out, iterations);
}

void SpringModel::fill(Pose& out, int iterations) const {
  const int n = grid().vertex_count();
  out.kind = PoseKind::grid;
  out.grid = grid();
  out.vertices.resize(n);
  const bool stack = options().support == Support::stack;
  for (int v = 0; v < n; ++v) {
    // The support penalty lets a vertex sink ~1e-9 m; report it on the stack.
    const double z = stack ? std::max(0.0, x_(3 * v + 2)) : x_(3 * v + 2);
    out.vertices[v] = {x_(3 * v), x_(3 * v + 1), z};
  }
  out.iterations = std::max(1, iterations);
  out.polygons.clear();
}

int SpringModel::solve_static(SpringSystem& sys, bool held, const Vec3& from, const Vec3& to) {
  // Continuation in λ ∈ [0, 1]: gravity from the level the state is at rest
  // under to full, and the corner along its path. A step of λ that Newton does
  // not finish in kStepIterations is undone and halved; a finished one doubles
  // the next (at most kStaticSubstep·W of corner travel per step).
  // If that fails at the physical stiffness, the same continuation is run with
  // the membrane softened by 10⁻⁴ and then stiffened ×10 at a time, each stage
  // warm-started from the last: Newton on a nearly inextensible sheet crawls
  // (each linearized step moves vertices along tangents, which stretches the
  // stiff membrane to second order), while on a soft membrane it turns the sheet
  // freely, and each ×10 stage then changes the shape very little.
  v_.setZero();
  solver_.tolerance = 1e-10;
  solver_.max_cg_iterations = 12;
  const Eigen::VectorXd start = x_;
  const double g0 = gravity_level_;
  int iterations = 0;
  // A converged pose, by whichever path: at rest under full gravity, and the
  // corner's move from the start remembered for the next pose's secant predictor.
  auto settled = [&] {
    gravity_level_ = 1.0;
    if (held) {
      const Eigen::Vector3d c = start.segment<3>(3 * corner_);
      x_before_ = start;
      last_move_ = Eigen::Vector3d(to.x - c.x(), to.y - c.y(), to.z - c.z());
    } else {
      last_move_.setZero();
    }
    return iterations;
  };
  // An attempt that did not converge: back to the state the pose started from.
  auto restore = [&] {
    x_ = start;
    sys.set_gravity_scale(g0);
  };
  auto continuation = [&](double tol_final, int per_step) -> bool {
    const double w = sheet().width;
    const Eigen::Vector3d c = x_.segment<3>(3 * corner_);
    const Vec3 c0 = held ? Vec3{c.x(), c.y(), c.z()} : from;
    const double dist = held ? std::hypot(to.x - c0.x, to.y - c0.y) + std::abs(to.z - c0.z) : 0;
    const double max_step = dist > 0 ? std::min(1.0, kStaticSubstep * w / dist) : 1.0;
    const double gstart = sys.gravity_scale();
    if (max_step >= 1.0 && gstart >= 1.0) {
      // Nothing to continue along (the corner is there, gravity full): one
      // Newton solve with a larger budget; halving would repeat it unchanged.
      if (held) set_corner(true, to);
      int used = 0;
      const int budget = std::min(10 * per_step, budget_ - iterations);
      if (budget <= 0) return false;
      const bool ok = newton(sys, tol_final, budget, used);
      iterations += used;
      return ok;
    }
    double lam = 0, step = max_step, lam_prev = -1;
    Eigen::VectorXd saved, x_prev, x_pred;
    while (lam < 1.0) {
      const double next = std::min(1.0, lam + step);
      const bool last = next >= 1.0;
      saved = x_;
      sys.set_gravity_scale(gstart + (1.0 - gstart) * next);
      if (held) set_corner(true, last ? to : corner_on_path(c0, to, next));
      if (lam_prev >= 0) {
        // Secant predictor along the continuation path: x(λ) extrapolated from
        // the last two solutions, kept only when it lowers the energy.
        x_pred = x_ + (saved - x_prev) * ((next - lam) / (lam - lam_prev));
        if (held) x_pred.segment<3>(3 * corner_) = x_.segment<3>(3 * corner_);
        for (int v = 0; v < sys.vertex_count(); ++v)
          if (sys.is_fixed(v)) x_pred.segment<3>(3 * v) = x_.segment<3>(3 * v);
        if (x_pred.allFinite() && sys.energy(x_pred) < sys.energy(x_)) x_ = x_pred;
      }
      const int budget = std::min(per_step, budget_ - iterations);
      if (budget <= 0) return false;
      int used = 0;
      const bool ok = newton(sys, last ? tol_final : std::max(tol_final, 1e-3), budget, used);
      iterations += used;
      if (ok) {
        x_prev = saved;
        lam_prev = lam;
        lam = next;
        step = std::min(max_step, 2 * step);
        continue;
      }
      x_ = saved;
      step *= 0.5;
      if (step < 1e-2 * max_step) {
        // A limit point (the sheet snaps, e.g. a buckled flap flips over):
        // no continuation step converges nearby, so take the rest of the path
        // at once with a long budget and let the damped Newton (large μ, a
        // pseudo-time march) fall through to the branch beyond.
        sys.set_gravity_scale(1.0);
        if (held) set_corner(true, to);
        const int long_budget = std::min(10 * per_step, budget_ - iterations);
        if (long_budget <= 0) return false;
        int used = 0;
        const bool ok_long = newton(sys, tol_final, long_budget, used);
        iterations += used;
        return ok_long;
      }
    }
    return true;
  };
  // A pose that is not a small move from a warm one takes the stiffness path:
  // measured on a drag across the page at 16×24, a pose at the physical
  // stiffness straight away took 2–3× the Newton iterations of the path
  // through the softened membrane (the crawl above). A small move first tries
  // Newton straight to the target (below): on the 16×24 drag in 0.01 W steps
  // with the secant predictor and inexact Newton, 10 iterations per pose
  // instead of 29 (median CPU time 157 → 40 ms per pose).
  bool warm = g0 >= 1.0;
  x_ = start;
  sys.set_gravity_scale(g0);
  if (!warm && !held && options().support == Support::none) {
    // A cold free sheet in the air: Newton from where beam theory puts it
    // (free_start: hanging from a hinge, or on the elastica for a sheet with
    // no bending stiffness when flat), not the load continuation from flat,
    // which never converged for spring-basic (680 iterations at 16×24, then
    // failure). If Newton does not converge from there, the continuation
    // below runs from flat as before.
    if (free_start(sys) &&
        newton_at_full_load(sys, std::min(kFreeStartBudget, budget_), false, iterations))
      return settled();
    restore();
  }
  if (!warm && held && options().support == Support::stack) {
    // A cold start on the stack: first let gravity press the sheet onto the
    // stack with the corner where it lies (the active set holds it flat, a few
    // iterations), then move the corner as from any warm pose. Ramping gravity
    // and the corner together through a very soft membrane met limit points.
    sys.set_gravity_scale(1.0);
    sys.set_membrane_scale(1.0);
    int used = 0;
    if (newton(sys, tol_, std::min(50, budget_), used)) {
      warm = true;
      iterations += used;
    } else {
      restore();
    }
  }
  const bool fine = grid().vertex_count() >= kCoarseLiftVertices;
  // The longer direct reach and the walked fallback: a smooth sheet on a grid
  // the coarse lift does not serve.
  const bool long_reach = !fine && sys.energy_is_smooth();
  if (warm && held) {
    // A small move from a warm pose (the viewer's pointer messages are a few
    // millimetres apart, the precompute's lattice points about 0.09 W): first
    // Newton straight to the target at the physical stiffness, with a budget,
    // from the better (lower energy) of the warm pose and its secant
    // extrapolation along the last move; only if that does not converge, the
    // paths below from the warm pose.
    const Eigen::Vector3d c = x_.segment<3>(3 * corner_);
    const Eigen::Vector3d move(to.x - c.x(), to.y - c.y(), to.z - c.z());
    const double reach = (long_reach ? kDirectMoveSmooth : kDirectMove) * sheet().width;
    if (move.norm() <= reach) {
      sys.set_gravity_scale(1.0);
      sys.set_membrane_scale(1.0);
      set_corner(true, to);
      double e = sys.energy(x_);
      if (last_move_.norm() > 0 && x_before_.size() == x_.size() &&
          move.dot(last_move_) > 0.9 * move.norm() * last_move_.norm()) {
        Eigen::VectorXd pred = x_ + (move.norm() / last_move_.norm()) * (x_ - x_before_);
        take_start_if_lower(sys, pred, e);
      }
      // On the grids the coarse lift serves, also the warm pose moved by the
      // coarse model's change between the two targets (coarse_change_predictor):
      // at 100×100 the lift-off line moves ~6 columns per 0.01 W step, which
      // neither the warm pose nor its secant extrapolation (the contacts stay
      // where they were) anticipates, and the active set moves about a column
      // per Newton iteration. spring-dihedral's drag there (scratch driver, 4
      // poses after the first lift, 0.01 W steps): 42/16/15/13 → 11/9/7/7
      // iterations, 17.5/7.4/6.9/5.7 → 5.6/4.0/3.7/3.2 s; the coarse pose costs
      // 30–50 ms. spring-bend's kinked Newton is not helped (its iterations
      // within ±10%).
      Eigen::VectorXd cpred;
      if (fine && coarse_change_predictor(start, from, to, cpred)) take_start_if_lower(sys, cpred, e);
      const int direct = fine ? kDirectBudgetFine : kDirectBudget;
      if (newton_at_full_load(sys, std::min(direct, budget_), true, iterations)) return settled();
      restore();
    }
  }
  if (warm && held) {
    if (coarse_lift(sys, to, iterations)) return settled();
    restore();
  }
  bool ok = true;
  for (double m = warm ? 1e-2 : 1e-4; ok && m <= 1.0 + 1e-12; m *= 10) {
    sys.set_membrane_scale(std::min(m, 1.0));
    ok = continuation(m >= 1.0 - 1e-12 ? tol_ : 1e-3, 40);
  }
  if (!ok && warm && held && long_reach) {
    // The corner walked there at the physical stiffness instead, each
    // kStaticSubstep warm-started, with kWalkBudget iterations: the
    // softened path meets the late turn's limit point at every stage (a cold
    // spring-basic pose at x = −0.12 m failed that way after 680 iterations;
    // walked after it, it converges, 1,523 in all). Not first: on the cold
    // poses at x = 0.12, 0.05, −0.05 (and −0.12) m that the softened path does
    // reach, walking took 1.5–1.6× its iterations for spring-dihedral (0.7–1.1×
    // for spring-basic).
    restore();
    sys.set_gravity_scale(1.0);
    sys.set_membrane_scale(1.0);
    ok = continuation(tol_, kWalkBudget);
  }
  sys.set_gravity_scale(1.0);
  sys.set_membrane_scale(1.0);
  if (!ok)
    fail("Newton did not converge to tolerance " + std::to_string(tol_) + " in " +
         std::to_string(iterations) + " iterations");
  if (sys.max_strain(x_) > sys.parts().strain_bound)
    fail("strain past " + std::to_string(sys.parts().strain_bound));
  return settled();
}

bool SpringModel::free_start(const SpringSystem& sys) {
  // The clamp or hinge is the last fixed column (column 0, or 1 for a model
  // that clamps with two fixed columns); the strip beyond it has length L.
  // Every row takes the same profile (bx, bz) over the columns (a column's
  // rest x is the same in every row).
  const Grid& g = grid();
  double clamp = 0;
  for (int v = 0; v < g.vertex_count(); ++v)
    if (sys.is_fixed(v)) clamp = std::max(clamp, rest_(3 * v));
  const double length = sheet().width - clamp;
  std::vector<double> bx(g.nx), bz(g.nx);
  if (options().spine == Spine::hinged) {
    // Hanging straight down: a free hinge carries no moment, so this is the
    // equilibrium of any bending law.
    for (int i = 0; i < g.nx; ++i) {
      bx[i] = std::min(rest_(3 * i), clamp);
      bz[i] = -std::max(0.0, rest_(3 * i) - clamp);
    }
  } else {
    // Clamped: it sags as the heavy elastica of κ = q L³ / D, q the sheet's
    // weight per area. Only for a sheet whose flat state has no bending
    // stiffness (spring-basic: Provot's bend springs change length only to
    // second order in the deflection, so its flat Hessian is singular under
    // gravity): the others converge from flat, spring-bend faster (30–100
    // iterations at 16×24 against 110–220 from the elastica: its one-sided
    // springs).
    if (!sys.flat_has_no_bending_stiffness(rest_)) return false;
    const double d = stock_.bending_stiffness();
    if (!(length > 0) || !(d > 0)) return false;
    const double kappa = stock_.grammage * sys.parts().gravity * length * length * length / d;
    if (!std::isfinite(kappa) || kappa > 1e4) return false;
    solvers::ElasticaShape e;
    try {
      e = solvers::heavy_elastica(kappa);
    } catch (const InvalidInput&) {
      return false;
    }
    // Each segment of a row keeps its rest length, turned to the elastica's
    // tangent at its middle: sampling x(s), z(s) at the vertices instead puts
    // them on chords shorter than their arcs (by h²φ'²/24, ~1e-5 here, ten
    // times the membrane strain gravity causes), and spring-bend's
    // tension-only springs then all start slack (its cantilever took 170–250
    // Newton iterations from there, 30–100 from flat).
    for (int i = 0; i < g.nx; ++i) {
      const double x0 = rest_(3 * i);
      if (x0 <= clamp || i == 0) {
        bx[i] = x0;
        bz[i] = 0;
        continue;
      }
      const double xp = std::max(rest_(3 * (i - 1)), clamp), h = x0 - xp;
      const double phi = e.phi_at(std::clamp((0.5 * (xp + x0) - clamp) / length, 0.0, 1.0));
      bx[i] = bx[i - 1] + h * std::cos(phi);
      bz[i] = bz[i - 1] - h * std::sin(phi);
    }
  }
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const int v = j * g.nx + i;
      if (sys.is_fixed(v)) continue;
      x_(3 * v) = bx[i];
      x_(3 * v + 1) = rest_(3 * v + 1);
      x_(3 * v + 2) = rest_(3 * v + 2) + bz[i];
    }
  return x_.allFinite();
}

bool SpringModel::coarse_lift(SpringSystem& sys, const Vec3& to, int& iterations) {
  // Nested iteration: the static solver's active set of contacts with the
  // stack moves by about one vertex per Newton iteration (the lift-off line
  // of a sheet raised at its corner advances a column at a time: each
  // linearization frees the vertex next to the lifted ones and pins the rest,
  // and a plate's reactions alternate in sign along a row of supports), so the
  // first lift from the flat sheet at 100×100 did not converge in 200
  // iterations, through any continuation. The same pose on a grid 2× coarser
  // costs little and puts the lift-off line within a coarse spacing of its
  // place; its bilinear interpolation is the fine grid's starting point.
  const Grid& g = grid();
  if (g.vertex_count() < kCoarseLiftVertices) return false;
  const int budget = std::min(150, budget_ - iterations);
  if (budget <= 0) return false;
  if (!coarse_pose(to)) return false;
  Eigen::VectorXd xf;
  prolong(coarse_->positions(), xf);
  as_start(sys, xf);
  x_ = xf;
  set_corner(true, to);
  return newton_at_full_load(sys, budget, true, iterations);
}

bool SpringModel::coarse_pose(const Vec3& to) {
  if (edge_load_ > 0) return false;  // the coarse model carries no edge load
  const Grid& g = grid();
  if (!coarse_) {
    ModelOptions o = options();
    o.grid = {std::max(3, (g.nx - 1 + kCoarseFactor - 1) / kCoarseFactor + 1),
              std::max(3, (g.ny - 1 + kCoarseFactor - 1) / kCoarseFactor + 1)};
    o.physics_grid = o.grid;  // that sheet itself (not resampled from kSpringPhysicsSide)
    // A budget of its own: the coarse model now poses at every small move (the
    // predictor), so a sheet it cannot pose must not cost the default budget
    // each time. At most 135 were used on the 100×100 drags of bench_springs
    // (spring-bend's 26×26 model; spring-dihedral's at most 71); spring-basic's
    // 51×51 model took 1,225 for the bench's first lift (3 minutes), which the
    // 100×100 sheet then failed from anyway.
    o.max_iterations = kCoarseBudget;
    coarse_ = make_coarse(o);
  }
  Pose scratch;
  try {
    coarse_->run(true, to, scratch);
  } catch (const SolveError&) {
    coarse_target_.reset();
    return false;
  }
  coarse_target_ = Eigen::Vector3d(to.x, to.y, to.z);
  return true;
}

void SpringModel::prolong(const Eigen::VectorXd& xc, Eigen::VectorXd& out) const {
  // Bilinear interpolation of the coarse grid's vertex vectors at the fine
  // grid's vertices (both span the same sheet).
  const Grid& g = grid();
  const Grid& cg = coarse_->grid();
  out.resize(3 * g.vertex_count());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double s = double(i) / (g.nx - 1) * (cg.nx - 1), t = double(j) / (g.ny - 1) * (cg.ny - 1);
      const int i0 = std::min(int(s), cg.nx - 2), j0 = std::min(int(t), cg.ny - 2);
      const double a = s - i0, b = t - j0;
      auto c = [&](int di, int dj) { return xc.segment<3>(3 * ((j0 + dj) * cg.nx + i0 + di)); };
      out.segment<3>(3 * (j * g.nx + i)) =
          (1 - b) * ((1 - a) * c(0, 0) + a * c(1, 0)) + b * ((1 - a) * c(0, 1) + a * c(1, 1));
    }
}

bool SpringModel::coarse_change_predictor(const Eigen::VectorXd& start, const Vec3& from,
                                          const Vec3& to, Eigen::VectorXd& pred) {
  // The fine pose moved by the coarse model's change between the two corner
  // targets (the coarse model is kept at the fine one's last target; if it is
  // not, it is brought there first).
  const Eigen::Vector3d f(from.x, from.y, from.z);
  if (!coarse_target_ || (*coarse_target_ - f).norm() > 1e-9 * sheet().width) {
    if (!coarse_pose(from)) return false;
  }
  const Eigen::VectorXd before = coarse_->positions();
  if (!coarse_pose(to)) return false;
  Eigen::VectorXd d;
  prolong(coarse_->positions() - before, d);
  pred = start + d;
  return true;
}

void SpringModel::as_start(const SpringSystem& sys, Eigen::VectorXd& cand) const {
  for (int v = 0; v < sys.vertex_count(); ++v)
    if (sys.is_fixed(v)) cand.segment<3>(3 * v) = x_.segment<3>(3 * v);
  if (options().support == Support::stack)
    for (int v : sys.free_vertices()) cand(3 * v + 2) = std::max(cand(3 * v + 2), 0.0);
}

void SpringModel::take_start_if_lower(const SpringSystem& sys, Eigen::VectorXd& cand, double& e) {
  as_start(sys, cand);
  if (!cand.allFinite()) return;
  const double ec = sys.energy(cand);
  if (ec < e) {
    x_.swap(cand);
    e = ec;
  }
}

bool SpringModel::newton_at_full_load(SpringSystem& sys, int budget, bool inexact,
                                      int& iterations) {
  sys.set_gravity_scale(1.0);
  sys.set_membrane_scale(1.0);
  int used = 0;
  const bool ok = newton(sys, tol_, budget, used, inexact);
  iterations += used;
  return ok && sys.max_strain(x_) <= sys.parts().strain_bound;
}

void SpringModel::trial_point(const SpringSystem& sys, const Eigen::VectorXd& p, double alpha,
                              const std::vector<char>& contact, Eigen::VectorXd& xt,
                              std::vector<char>& contact_t) const {
  xt = x_;
  sys.scatter_add(p, xt, alpha);
  contact_t = contact;
  if (sys.parts().support)
    for (int v : sys.free_vertices())
      if (xt(3 * v + 2) < 0) {
        xt(3 * v + 2) = 0;
        contact_t[v] = 1;
      }
}

bool SpringModel::backtrack(SpringSystem& sys, const Eigen::VectorXd& p, double gp, double php,
                            double& e, Eigen::VectorXd& g, std::vector<char>& contact) {
  // Newton's step p was refused (the energy rose). Before the next iteration
  // pays for a new solve with a larger μ, try x + αp for α = 1/2, 1/4, …
  // (energy evaluations only) and take the first whose decrease is at least
  // 1e-4 of the quadratic model's, −(α gᵀp + ½ α² pᵀHp) (Armijo's condition on
  // the model; Nocedal & Wright 2006, §3.1). Why: on spring-bend's one-sided
  // springs (a tension-only spring's stiffness jumps from k to 0 at its rest
  // length, where a sheet lying on the stack has most of them) a full step
  // that makes slack springs taut raises the energy where the model predicted
  // a fall, and μ had to grow ×8 per refused iteration, 8–10 times, before the
  // step was short enough; the 16×24 drag (30 poses, 0.01 W) took 59 Newton
  // iterations a pose and 7.1 s, with this 25 and 2.6 s.
  double alpha = 1;
  for (int k = 0; k < kBacktrackSteps; ++k) {
    alpha *= 0.5;
    trial_point(sys, p, alpha, contact, bt_x_, bt_contact_);
    const double ea = sys.energy(bt_x_);
    const double predicted = -(alpha * gp + 0.5 * alpha * alpha * php);
    if (std::isfinite(ea) && e - ea > 0 && e - ea >= 1e-4 * predicted) {
      x_.swap(bt_x_);
      e = sys.gradient(x_, g);
      contact.swap(bt_contact_);
      return true;
    }
  }
  return false;
}

bool SpringModel::newton(SpringSystem& sys, double tol, int budget, int& iterations,
                         bool inexact) {
  // Levenberg–Marquardt trust region on the total energy with the exact
  // Hessian: solve (H + μM) p = −∇E, take p if the energy falls, and adapt μ by
  // the ratio ρ of actual to predicted decrease. μ = 0 is Newton's step
  // (quadratic convergence at the end); a large μ is a short backward-Euler-like
  // step of size 1/√μ. The exact Hessian, geometric stiffness included, is
  // the first choice (the projected one throughout took 5× the iterations per
  // pose on the 10×10 and 16×24 drags, and spring-bend's first lift failed);
  // where H + μM is not positive definite (the bending of a buckled sheet is
  // non-convex, a compressed membrane spring's transverse stiffness −T/l is
  // large), that iteration uses the projected Hessian
  // (SpringSystem::Linearization::psd) + μM instead, and μ is raised only if
  // that fails too. Not the integrators' smooth_psd: it prices a slack
  // tension-only spring as a stretched one, and with it spring-bend's Newton
  // lost 4 of the stability sweep's 36 abrupt jumps (with psd: none).
  // Raising μ tenfold per attempt on the exact Hessian, as
  // before, ended at 100×100 at μ ≈ 1e12 (μ·m ≈ 1e6 N/m, the membrane's own
  // stiffness) and 0.3 mm steps; with the fallback the 16×24 spring-dihedral
  // drag takes 31 instead of 67 ms per pose. A step is also capped at
  // kStaticSubstep·W of vertex travel.
  //
  // Contact with the stack (support): the penalty's kink at z = 0 stalls Newton
  // (a vertex above it sees no stiffness, overshoots into it, and back), so the
  // static solver treats contact as an active set instead: a vertex in the set
  // is held at z = 0 (its z dof is pinned in the Newton matrix); a step that
  // takes a free vertex below 0 is projected back to 0 and the vertex joins the
  // set (projected Newton for the bound z ≥ 0); a vertex leaves the set when the
  // rest of the energy pulls it up (∂E/∂z < 0). At the answer every contact
  // pushes on the stack, every other vertex is at z ≥ 0 with zero force: the
  // penalty equilibrium of the integrators to within its sinking, f/k_c ≈ 1e-9 m.
  Eigen::VectorXd g, gr, p, xt, gt, hp;
  std::vector<char> contact_t;  // the trial point's contacts
  const double mu0 = std::pow(fundamental_frequency(stock_, sheet()), 2);
  const double max_move = kStaticSubstep * sheet().width;
  const bool support = sys.parts().support;
  const auto& fv = sys.free_vertices();
  const auto& mass = sys.parts().mass;
  const double gravity = sys.parts().gravity;
  std::vector<char> contact(x_.size() / 3, 0);
  if (support)
    for (int v : fv)
      if (x_(3 * v + 2) <= 0) {
        x_(3 * v + 2) = 0;
        contact[v] = 1;
      }
  double mu = 0;
  iterations = 0;
  double e = sys.gradient(x_, g);
  // The residual with contacts: their z force may push (≥ 0) freely.
  auto residual = [&](const Eigen::VectorXd& grad) {
    double r = 0;
    for (int v : fv) {
      const double w = mass[v] * gravity;
      double m = std::max(std::abs(grad(3 * v)), std::abs(grad(3 * v + 1)));
      m = std::max(m, contact[v] ? std::max(0.0, -grad(3 * v + 2)) : std::abs(grad(3 * v + 2)));
      r = std::max(r, m / w);
    }
    return r;
  };
  // With @p inexact, inexact Newton (Eisenstat & Walker 1996, choice 2, as in
  // Newmark's iteration): the linear solve to a relative η_k = 0.9
  // (r_k/r_{k−1})², safeguarded, in [1e-10, kEtaMax], or until the linear
  // residual is a tenth of the pose's tolerance (in vertex weights) outright.
  // Else to a relative 1e-10. Only the direct attempt of a small move is
  // inexact: on spring-bend's kinked energy (one-sided springs) inexact steps
  // lost the 10×10 drag's last pose (2000 iterations without converging).
  constexpr double kEtaMax = 0.05;
  double min_weight = std::numeric_limits<double>::infinity();
  for (int v : fv) min_weight = std::min(min_weight, mass[v] * gravity);
  double r_prev = -1, eta = kEtaMax;
  for (int it = 0; it <= budget; ++it) {
    if (!std::isfinite(e) || !g.allFinite()) fail("non-finite energy or force");
    // Release contacts the sheet pulls up from the stack.
    for (int v : fv)
      if (contact[v] && g(3 * v + 2) < 0) contact[v] = 0;
    const double r = residual(g);
    if (r <= tol) {
      sys.set_pinned_z({});
      return true;
    }
    if (it == budget) break;
    iterations = it + 1;
    if (r_prev > 0) {
      double en = 0.9 * (r / r_prev) * (r / r_prev);
      if (0.9 * eta * eta > 0.1) en = std::max(en, 0.9 * eta * eta);
      eta = std::clamp(en, 1e-10, kEtaMax);
    }
    r_prev = r;
    solver_.tolerance = inexact ? eta : 1e-10;
    solver_.absolute_tolerance = inexact ? 0.1 * tol * min_weight : 0.0;
    sys.gather(g, gr);
    for (std::size_t f = 0; f < fv.size(); ++f)
      if (contact[fv[f]]) gr(3 * f + 2) = 0;
    sys.set_pinned_z(contact);
    bool ok = false;
    // One assembly per iteration; a raised μ only shifts the diagonal.
    sys.assemble(x_, mu, 0.0, 1.0);
    for (int attempt = 0; attempt < 24 && !ok; ++attempt) {
      p.setZero(gr.size());
      ok = solver_.solve(sys.matrix(), -gr, p) && p.dot(gr) < 0;
      if (!ok && attempt == 0) {
        // Indefinite: the projected (PSD) Hessian + μM for this iteration.
        sys.assemble(x_, mu, 0.0, 1.0, SpringSystem::Linearization::psd);
        continue;
      }
      if (!ok) {
        const double raised = std::max(mu0, 10 * mu);
        sys.add_mass_shift(raised - mu);
        mu = raised;
      }
    }
    if (!ok) break;
    double maxd = 0;
    for (Eigen::Index k = 0; k < p.size(); k += 3) maxd = std::max(maxd, p.segment<3>(k).norm());
    if (maxd > max_move) {
      p *= max_move / maxd;
      maxd = max_move;
    }
    // Predicted decrease of the energy's quadratic model gᵀp + ½ pᵀHp (H from
    // the assembled H + μM).
    hp = sys.matrix() * p;
    double pmp = 0;
    for (std::size_t f = 0; f < fv.size(); ++f) pmp += mass[fv[f]] * p.segment<3>(3 * f).squaredNorm();
    const double predicted = -(gr.dot(p) + 0.5 * (p.dot(hp) - mu * pmp));
    trial_point(sys, p, 1.0, contact, xt, contact_t);
    const double et = sys.gradient(xt, gt);
    const double actual = e - et;
    const double noise = 1e-13 * std::abs(e) + 1e-300;
    const double rho = predicted > noise ? actual / predicted : (actual >= -noise ? 1.0 : -1.0);
    const bool accept = std::isfinite(et) && gt.allFinite() && (actual > 0 || (actual >= -noise && residual(gt) < r));
    if (accept) {
      x_ = xt;
      g = gt;
      e = et;
      contact = contact_t;
      if (rho > 0.75 && rho < 1.33) {
        mu /= 10;
      } else if (rho > 0.5) {
        mu /= 3;
        if (mu < 1e-3 * mu0) mu = 0;
      } else if (rho < 0.1) {
        mu = std::max(mu0, 2 * mu);
      }
    } else if (std::isfinite(et) && backtrack(sys, p, gr.dot(p), p.dot(hp) - mu * pmp, e, g, contact)) {
      // A shortened step did lower the energy: the trust region was too
      // large, but not by the 8× a rejection assumes.
      mu = std::max(mu0, 2 * mu);
    } else {
      mu = std::max(mu0, 8 * mu);
    }
  }
  sys.set_pinned_z({});
  return false;
}

int SpringModel::integrate(SpringSystem& sys, bool held, const Vec3& from, const Vec3& to) {
  const double dt = dt_;
  const auto& parts = sys.parts();
  // How exactly a time step's linear system is solved (preconditioned CG on
  // the factor of an earlier step's matrix, sparse_solver.hpp), in the units
  // that decide whether the sheet is at rest: a residual force below
  // kStepForce = 0.1 tol of the lightest vertex's weight (the tolerance Newmark's
  // Newton iteration of a step already had). BDF2's system is an impulse
  // balance (⅔Δh × forces): its residual must be below ⅔Δh kStepForce, so that
  // the step is that of the exact solve under a force perturbation ten times
  // smaller than what counts as at rest. Tighter (it was a relative 1e-6 of the
  // right-hand side) only cost CG iterations: at 100×100 each is a ~13 ms
  // back-substitution.
  double min_weight = std::numeric_limits<double>::infinity();
  for (int v : sys.free_vertices()) min_weight = std::min(min_weight, parts.mass[v] * parts.gravity);
  const double step_force = std::max(0.1 * tol_, 1e-9) * min_weight;
  solver_.tolerance = 1e-12;
  solver_.absolute_tolerance = (2 * dt / 3) * step_force;
  solver_.max_cg_iterations = 10;  // then refactorize (at 100×100 BDF2: 490 ms per step against 850 with 30)
  const Eigen::VectorXd& m = sys.mass_dofs();
  // Corner ramp: along the path at constant speed in arc length (sampled; the
  // path's parameter is not arc length: the heuristic height rises steeply at
  // the edge of the page, so equal steps of it put most of the lift in the
  // first step), at kCornerSpeed.
  int ramp = 0;
  constexpr int kPathSamples = 256;
  std::vector<double> path_length(kPathSamples + 1, 0.0);  // cumulative, at t = k / kPathSamples
  if (held) {
    double len = 0;
    Vec3 prev = from;
    for (int k = 1; k <= kPathSamples; ++k) {
      const Vec3 q = corner_on_path(from, to, double(k) / kPathSamples);
      len += norm(q - prev);
      path_length[k] = len;
      prev = q;
    }
    // At most one grid spacing per step: a step cannot follow a corner that
    // jumps past its neighbours (at 100×100 and Δh = 20 ms, 0.5 m/s is 7
    // spacings per step and BDF2 met a strain of 7 in the first step). Coarser
    // grids (spacing ≥ 1 cm at 20 ms, ≥ 2.5 mm at 5 ms) keep 0.5 m/s.
    const Spacing h = grid_spacing(sheet(), grid());
    const double speed = std::min(kCornerSpeed, std::min(h.hx, h.hy) / dt);
    ramp = static_cast<int>(std::ceil(len / speed / dt));
  }
  const double ke_cap = 10.0 * weight_ * (sheet().width + sheet().height);
  const double e_eps = 1e-9 * weight_ * sheet().width;
  Eigen::VectorXd g, fd, gr, fr, rhs, dv, w, tmp, x_prev, v_prev, acc, xp, vp, ap;
  Eigen::VectorXd x_back1, x_back2;  // Newmark: the positions one and two steps back
  int history = 0;
  bool have_prev = false;
  double em_prev = std::numeric_limits<double>::infinity();
  int rising = 0;
  const std::vector<int>& fv = sys.free_vertices();
  auto speed_max = [&]() {
    double s = 0;
    for (int v : fv) s = std::max(s, v_.segment<3>(3 * v).lpNorm<Eigen::Infinity>());
    return s;
  };
  // H·w on the free dofs from A = a·M + c·C + k·H: H w = (A w − a M w − c C w)/k.
  auto hessian_times = [&](double a, double c, double k, const Eigen::VectorXd& wr,
                           Eigen::VectorXd& out) {
    out = sys.matrix() * wr;
    tmp = Eigen::VectorXd::Zero(x_.size());
    sys.scatter_add(wr, tmp);
    Eigen::VectorXd cw;
    sys.damping_force(tmp, cw);  // −C w
    Eigen::VectorXd cwr, mr;
    sys.gather(cw, cwr);
    sys.gather(m, mr);
    out = (out - a * mr.cwiseProduct(wr) + c * cwr) / k;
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
      t = (double(k - 1) + (l1 > l0 ? (target - l0) / (l1 - l0) : 1.0)) / kPathSamples;
    }
    const Vec3 c = t >= 1.0 ? to : corner_on_path(from, to, t);
    const Eigen::Vector3d old = x_.segment<3>(3 * corner_);
    set_corner(true, c);
    v_.segment<3>(3 * corner_) = (x_.segment<3>(3 * corner_) - old) / dt;
  };
  if (integrator_ == Integrator::newmark) {
    sys.gradient(x_, g);
    sys.damping_force(v_, fd);
    acc = Eigen::VectorXd::Zero(x_.size());  // fixed and massless ghost vertices: 0
    for (int v : fv)
      acc.segment<3>(3 * v) = (fd - g).segment<3>(3 * v) / parts.mass[v];
  }
  Eigen::VectorXd mr;
  sys.gather(m, mr);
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
    switch (integrator_) {
      case Integrator::explicit_euler: {
        // Eq. 7–8 (symplectic: position from the new velocity), then §4.1.2.
        sys.damping_force(v_, fd);
        for (int v : fv) {
          v_.segment<3>(3 * v) += dt * (fd.segment<3>(3 * v) - g.segment<3>(3 * v)) / parts.mass[v];
          x_.segment<3>(3 * v) += dt * v_.segment<3>(3 * v);
        }
        move_corner(n);
        sys.limit_strain(x_);
        break;
      }
      case Integrator::bdf2: {
        // Eqs. 13–15 linearized once per step (Choi & Ko): with p, v the state
        // at h − Δh and p', v' at h, solve for Δv = v'' − v'
        //   [M + ⅔Δh C + 4⁄9 Δh² H] Δv = ⅓ M (v' − v) + ⅔Δh [F' − H (⅓(p' − p) + ⅔Δh v')],
        // p'' = 4⁄3 p' − ⅓ p + ⅔ Δh v''. The first step of a pose is backward
        // Euler: [M + Δh C + Δh² H] Δv = Δh (F' − Δh H v'), p'' = p' + Δh v''.
        move_corner(n);
        sys.gradient(x_, g);
        sys.damping_force(v_, fd);
        sys.gather(Eigen::VectorXd(fd - g), fr);
        Eigen::VectorXd xr, vr, hw;
        sys.gather(x_, xr);
        sys.gather(v_, vr);
        if (!have_prev) {
          sys.set_contact_band(kBdf2ContactBand);
          sys.assemble(x_, 1.0, dt, dt * dt, SpringSystem::Linearization::smooth_psd);
          sys.set_contact_band(0);
          hessian_times(1.0, dt, dt * dt, vr, hw);
          rhs = dt * (fr - dt * hw);
        } else {
          Eigen::VectorXd xpr, vpr;
          sys.gather(x_prev, xpr);
          sys.gather(v_prev, vpr);
          sys.set_contact_band(kBdf2ContactBand);
          sys.assemble(x_, 1.0, 2 * dt / 3, 4 * dt * dt / 9,
                       SpringSystem::Linearization::smooth_psd);
          sys.set_contact_band(0);
          w = (xr - xpr) / 3 + (2 * dt / 3) * vr;
          hessian_times(1.0, 2 * dt / 3, 4 * dt * dt / 9, w, hw);
          rhs = mr.cwiseProduct(vr - vpr) / 3 + (2 * dt / 3) * (fr - hw);
        }
        // The Jacobian is the smooth positive semi-definite one of
        // SpringSystem::Linearization::smooth_psd: the exact one is indefinite under
        // compression (a compressed bend spring's transverse term) and jumps
        // whenever a one-sided spring switches, which made every 100×100 step
        // refactorize (4.8 s/step); the forces F' are exact, so the rest state
        // is the same.
        // Initial guess: the previous step's Δv (smooth in time).
        if (dv.size() != rhs.size()) dv.setZero(rhs.size());
        if (!solver_.solve(sys.matrix(), rhs, dv)) fail("BDF2 system not positive definite");
        Eigen::VectorXd vnew = vr + dv, xnew;
        if (!have_prev) {
          xnew = xr + dt * vnew;
        } else {
          Eigen::VectorXd xpr;
          sys.gather(x_prev, xpr);
          xnew = (4.0 / 3) * xr - xpr / 3 + (2 * dt / 3) * vnew;
        }
        x_prev = x_;
        v_prev = v_;
        have_prev = true;
        for (std::size_t f = 0; f < fv.size(); ++f) {
          x_.segment<3>(3 * fv[f]) = xnew.segment<3>(3 * f);
          v_.segment<3>(3 * fv[f]) = vnew.segment<3>(3 * f);
        }
        break;
      }
      case Integrator::newmark: {
        // Average-acceleration Newmark (§4.3.2, β = ¼, γ = ½), solved by Newton:
        //   a'(p') = 4/Δh² (p' − p − Δh v) − a,  v' = v + Δh/2 (a + a'),
        //   R(p') = M a' − F(p', v') = 0,  ∂R/∂p' = 4/Δh² M + 2/Δh C + H.
        //
        // Newton's starting point: the quadratic extrapolation 3p − 3p₋₁ + p₋₂
        // of the last three positions of this run (p + Δh v for the first two
        // steps), not the Taylor predictor p + Δh v + ½Δh² a: on the stiff
        // membrane the acceleration term moves each vertex by its own ½Δh² a,
        // which stretches springs (at 100×100 the first step's residual was 10⁶
        // vertex weights from it, and every step took 6 Newton iterations);
        // a smooth path's extrapolation keeps lengths to third order (residual
        // 15–30 weights, 3 iterations). Same equations, same tolerance.
        //
        // The Jacobian is the positive definite one of the projected Hessian
        // (SpringSystem::Linearization::smooth_psd): measured at 100×100, Newton takes
        // as many iterations with it as with the exact Hessian (a hinge's
        // dropped term is θ ∇²θ, θ ~ h κ small on a fine grid), the assembly is
        // 15 instead of 48 ms, and no indefinite first attempt is wasted.
        //
        // Inexact Newton (Eisenstat & Walker 1996, choice 2): the k-th linear
        // solve only to a relative η_k = 0.9 (‖R_k‖/‖R_{k−1}‖)², safeguarded by
        // 0.9 η_{k−1}² when that is above 0.1, in [1e-8, 0.02] (η₀ = 0.02), or to
        // half the step's tolerance outright: early iterations do not pay for
        // digits the next linearization discards. (η_max 0.5: 5 Newton
        // iterations per step instead of 3, 20% slower at 100×100; 0.02 best.)
        xp = x_;
        vp = v_;
        ap = acc;
        move_corner(n);
        if (history >= 2) {
          for (int v : fv)
            x_.segment<3>(3 * v) =
                3 * xp.segment<3>(3 * v) - 3 * x_back1.segment<3>(3 * v) + x_back2.segment<3>(3 * v);
        } else {
          for (int v : fv) x_.segment<3>(3 * v) += dt * vp.segment<3>(3 * v);
        }
        x_back2.swap(x_back1);
        x_back1 = xp;
        ++history;
        Eigen::VectorXd anew = acc, r;
        constexpr double eta_max = 0.02;
        double res_prev = -1, eta = eta_max;
        for (int k = 0; k < 20; ++k) {
          for (int v : fv) {
            anew.segment<3>(3 * v) = 4 / (dt * dt) *
                                         (x_.segment<3>(3 * v) - xp.segment<3>(3 * v) -
                                          dt * vp.segment<3>(3 * v)) -
                                     ap.segment<3>(3 * v);
            v_.segment<3>(3 * v) = vp.segment<3>(3 * v) +
                                   0.5 * dt * (ap.segment<3>(3 * v) + anew.segment<3>(3 * v));
          }
          sys.gradient(x_, g);
          sys.damping_force(v_, fd);
          Eigen::VectorXd full = m.cwiseProduct(anew) + g - fd;
          if (!full.allFinite()) fail("non-finite Newmark residual");
          const double res = sys.relative_residual(full);
          if (res <= std::max(0.1 * tol_, 1e-9)) break;
          if (res_prev > 0) {
            double e = 0.9 * (res / res_prev) * (res / res_prev);
            if (0.9 * eta * eta > 0.1) e = std::max(e, 0.9 * eta * eta);
            eta = std::clamp(e, 1e-8, eta_max);
          }
          res_prev = res;
          solver_.tolerance = eta;
          solver_.absolute_tolerance = 0.5 * step_force;
          sys.gather(full, r);
          sys.assemble(x_, 4 / (dt * dt), 2 / dt, 1.0, SpringSystem::Linearization::smooth_psd);
          dv.setZero(r.size());
          if (!solver_.solve(sys.matrix(), -r, dv)) fail("Newmark system not positive definite");
          sys.scatter_add(dv, x_);
        }
        acc = anew;
        break;
      }
    }
    if (!x_.allFinite() || !v_.allFinite()) fail("non-finite state after step " + std::to_string(n));
    const double strain = sys.max_strain(x_);
    if (strain > parts.strain_bound)
      fail("strain " + std::to_string(strain) + " past the bound " +
           std::to_string(parts.strain_bound) + " at step " + std::to_string(n));
    const double ke = 0.5 * v_.dot(m.cwiseProduct(v_));
    if (ke > ke_cap) fail("kinetic energy past its bound at step " + std::to_string(n));
    if (step_observer_) step_observer_();
  }
  fail("not at rest to tolerance " + std::to_string(tol_) + " after " + std::to_string(budget_) +
       " steps of " + std::to_string(dt) + " s");
}

}  // namespace pageturn::springs
