#pragma once
/// @file The common machinery of the three mass-spring models: boundary
/// conditions, the driven corner, warm starts, the four solvers and divergence
/// handling. Each model (basic, bend, dihedral) builds its
/// SpringParts and names its survey integrator.
///
/// Boundary conditions (docs/architecture.md, "Boundary conditions"):
/// - spine `hinged`: column i = 0 fixed at rest (free to rotate about it);
///   `clamped`: column 0 fixed and the tangent along +x held by a fixed ghost
///   column at x = −hx whose bend elements see the mirror image of column 1
///   (the second-order clamped condition w₋₁ = w₁ of finite differences;
///   spring-bend, spring-dihedral), or columns 0 and 1 fixed (spring-basic,
///   first order in h).
/// - support `stack`: the z ≥ 0 penalty of system.hpp; `none`: off.
/// - gravity along −z on the lumped masses.
/// - the grabbed corner (vertex (nx−1, 0) in the bottom-corner frame) is a hard
///   constraint: fixed at the target. Why hard: the survey drives it with "a
///   sequence of forces sufficient to bring it to the point" (§6.2) — which is
///   what a fixed vertex's reaction force is, exactly, with no drive stiffness to
///   tune (a stiff spring would either miss the target or add the stiffest mode
///   of the system, which is what limits explicit Euler's time step).
///   The corner is moved there along a path, not in one jump: the pointer's
///   planar position is interpolated from where the corner is to the target and
///   mapped through the shared target_for() (tearing constraint, heuristic
///   height), so an abrupt jump across the page becomes a turn over the spine,
///   never a straight line through it. The static solver takes that path in
///   substeps of at most 0.1 W (continuation), the integrators move the corner at
///   0.5 m/s along it (constant speed in arc length), at most one grid spacing
///   per time step.
///
/// Solvers (ModelOptions::solver):
/// - "fast": static Newton on the total potential energy, the equilibrium the
///   integrators settle to. Sparse Cholesky (CHOLMOD) reused across iterations
///   and poses as a CG preconditioner (sparse_solver.hpp), Levenberg–Marquardt
///   shift μM (a backward-Euler-like step of size 1/√μ), the projected Hessian
///   for an iteration where H + μM is indefinite, and acceptance by the ratio of
///   actual to predicted energy decrease; on grids of 2,500 vertices or more a
///   2× coarser model (with its own, down to fewer vertices) follows the
///   corner: a large move is first solved on it, and a small one starts from
///   the fine pose moved by its change. Warm-started.
/// - "survey": the model's integrator (explicit Euler + strain limit, BDF2,
///   Newmark), run until at rest.
/// At rest: every free vertex's residual force ≤ tol × its weight (and for the
/// integrators, every speed ≤ tol × 1 m/s). Defaults: tol = 1e-2 (fast), 1e-3
/// (survey).
///
/// Divergence (non-finite value, strain of a stretch spring or triangle area
/// past 50%, kinetic energy above ten times the work gravity could do over the
/// page's size, or mechanical energy rising for 50 steps after the corner
/// stopped) and non-convergence within the iteration budget throw SolveError
/// after resetting the state to the last pose that converged (rest at start).
/// A pose is only written on success, and it is always finite.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "models/core/model.hpp"
#include "models/solvers/newton.hpp"
#include "models/solvers/steppers.hpp"
#include "models/springs/system.hpp"

namespace pageturn::springs {

/// The survey integrator of a model (the steppers of models/solvers/steppers.hpp).
using Integrator = solvers::StepperKind;

/// The tuning of the fast solver (static Newton, static_solver.cpp and
/// newton.cpp). Each value is a trade between the strategies' reach and what
/// a failed attempt costs before the next strategy runs.
struct StaticSolverSettings {
  /// Largest corner move per continuation substep, and largest vertex travel
  /// of one Newton step, in page widths W: small enough that a linearization
  /// stays valid across it.
  double substep = 0.1;
  /// Newton iterations per pose in all (ModelOptions::max_iterations
  /// overrides): enough for the stability sweep's hardest abrupt jumps, whose
  /// softened path fails late and leaves the rest to the walk.
  int budget = 3000;
  /// The direct attempt from a warm pose: corner moves up to direct_move·W
  /// (a pointer's drag steps are a few millimetres, a lattice's ~0.09 W), at
  /// most direct_budget iterations; beyond, the softened path is cheaper.
  double direct_move = 0.05;
  int direct_budget = 40;
  /// The direct reach of a sheet whose energy is smooth (spring-basic,
  /// spring-dihedral) on grids below coarse_vertices: its Newton converges
  /// from further away; a larger budget than direct_budget would let the
  /// trust region march across the late turn's flop and land on either branch
  /// from one lattice line to the next.
  double direct_move_smooth = 0.15;
  /// The direct attempt's budget on the grids the coarse model serves: the
  /// contacts' lift-off line moves several columns per pointer step there,
  /// about one column per Newton iteration.
  int direct_budget_fine = 30;
  /// Iterations per substep of the corner walked at the physical stiffness,
  /// the smooth sheets' fallback when the softened path fails (a flop of the
  /// page's upper part takes hundreds).
  int walk_budget = 400;
  /// Grids of at least this many vertices solve a large move on a coarser
  /// grid first (coarse_lift()) and start a small one from the coarse
  /// model's change: below, the direct attempt and the continuation suffice.
  int coarse_vertices = 2500;
  /// The coarse grid is this many times coarser (2: nested iteration over
  /// three grids at 100×100, each a good start for the next).
  int coarse_factor = 2;
  /// The coarse model's own budget per pose: it poses at every small move, so
  /// a sheet it cannot pose must not cost the full budget each time.
  int coarse_budget = 400;
  /// Iterations for a cold free sheet from free_start() before the
  /// continuation from flat takes over (spring-basic's quartic energy near
  /// flat makes Newton crawl there).
  int free_start_budget = 1000;
  /// Halvings of a refused Newton step tried before μ is raised (backtrack()).
  int backtrack_steps = 12;
};

/// The tuning of the survey integrators (integrators.cpp).
struct IntegratorSettings {
  /// The corner's drive speed along its path, m/s: a brisk page turn.
  double corner_speed = 0.5;
  /// BDF2's contact band (SpringSystem::set_contact_band), m: a hundredth of
  /// a paper's thickness, so the support's stiffness switches smoothly.
  double bdf2_contact_band = 1e-6;
  /// Default step budgets: explicit Euler's steps are ~1000× shorter.
  int explicit_euler_budget = 2'000'000;
  int implicit_budget = 50'000;
};

class SpringModel : public PageModel {
 public:
  PoseKind kind() const override { return PoseKind::grid; }
  void pose_free(Pose& out) override;
  /// "newton" for --solver fast, else "explicit-euler", "bdf2" or "newmark".
  std::string solver() const override;
  double tolerance() const override { return tol_; }
  void reject_pose() override;
  /// The time step of the survey integrator in use (s).
  double time_step() const { return dt_; }
  bool uses_survey_integrator() const { return survey_; }

  /// The current state (3N positions, vertex-major, bottom-corner frame).
  const Eigen::VectorXd& positions() const { return x_; }
  /// Resets to the flat rest state (and forgets the warm start).
  void reset();
  /// A downward dead load of @p newtons (finite, ≥ 0; 0 removes it) along the
  /// free edge x = W, besides gravity: the end-shear cantilever of Sze, Liu &
  /// Lo 2004 (with --free, a clamped spine and no support). Resets the model.
  /// The coarse model of a fine grid does not carry it, so with a load only
  /// free poses are meant (a held pose then takes no coarse path).
  /// @throws InvalidInput for a negative or non-finite load.
  void set_edge_load(double newtons);
  /// The system with the corner held (true) or free (false): for tests.
  const SpringSystem& system(bool corner_held) const { return corner_held ? *held_ : *free_; }
  /// The sparse solver (its factorization and CG counters, for benchmarks).
  const solvers::ReusedFactorSolver& linear_solver() const { return solver_; }
  /// The stock after ModelOptions::stiffness_scale.
  const PaperStock& stock() const { return stock_; }
  /// Called after every time step of the survey integrator (benchmarks time the
  /// steps one by one with it); empty: none.
  void set_step_observer(std::function<void()> f) { step_observer_ = std::move(f); }
  void set_progress(std::function<void(const Progress&)> report, double seconds) override {
    progress_ = std::move(report);
    progress_seconds_ = seconds;
  }

 protected:
  SpringModel(const ModelOptions& options, Integrator survey);
  /// The same model with options @p o: the coarse model of a fine grid
  /// (coarse_pose()), made by the model itself.
  virtual std::unique_ptr<SpringModel> make_coarse(const ModelOptions& o) const = 0;
  /// Called by the concrete model's constructor with its elements; sets the
  /// masses' support stiffness and fixed sets, picks the defaults.
  void init(SpringParts parts, double default_survey_dt);
  /// Parts with the grid's lumped vertex masses (calibration.hpp) and the
  /// absolute damping of eq. 5, 2 ζ ω1 m per vertex (ω1 the page's slowest mode),
  /// and no elements yet.
  SpringParts lumped_parts(double damping_ratio) const;
  void pose_bottom(const Target& target, Pose& out) override;
  /// reachable_target_for: a target the sheet reaches without stretching.
  Target make_target(const Pointer& pointer) const override;

 private:
  void run(bool held, const Vec3& target, Pose& out);
  int solve_static(SpringSystem& sys, bool held, const Vec3& from, const Vec3& to);
  /// Newton to @p tol within @p budget iterations; false when it did not get
  /// there (state left where it stopped). Throws only on non-finite values.
  /// @p inexact: Eisenstat–Walker forcing of the linear solves (see the .cpp).
  bool newton(SpringSystem& sys, double tol, int budget, int& iterations, bool inexact = false);
  /// A large move at a fine grid: the same pose solved on a coarse grid,
  /// prolonged, then Newton at this grid (see the .cpp). False: not applicable
  /// or did not converge (state restored by the caller).
  bool coarse_lift(SpringSystem& sys, const Vec3& to, int& iterations);
  /// Newton to tol_ at full gravity and the physical membrane, within
  /// @p budget, its iterations added to @p iterations; true when it converged
  /// and the strain is within the bound (state left where it stopped).
  bool newton_at_full_load(SpringSystem& sys, int budget, bool inexact, int& iterations);
  /// Puts the free vertices where beam theory has a free sheet in the air:
  /// on the stock's heavy elastica (clamped) or hanging straight down
  /// (hinged). The static solver's starting point (see the .cpp); false if
  /// there is none.
  bool free_start(const SpringSystem& sys);
  /// Poses coarse_ (made on first use) with its corner at @p to; false if it fails.
  bool coarse_pose(const Vec3& to);
  /// Bilinear interpolation of a vector on coarse_'s vertices onto this grid's.
  void prolong(const Eigen::VectorXd& xc, Eigen::VectorXd& out) const;
  /// @p start moved by coarse_'s change from corner @p from to @p to.
  bool coarse_change_predictor(const Eigen::VectorXd& start, const Vec3& from, const Vec3& to,
                               Eigen::VectorXd& pred);
  /// Makes @p cand a starting point for Newton: the fixed vertices as in x_
  /// (the corner on its target), nothing below the stack.
  void as_start(const SpringSystem& sys, Eigen::VectorXd& cand) const;
  /// as_start(), then @p cand replaces x_ if it is finite and its energy is
  /// below @p e (x_'s), which becomes its energy.
  void take_start_if_lower(const SpringSystem& sys, Eigen::VectorXd& cand, double& e);
  /// One static pose in progress: what its strategies share.
  struct StaticPose;
  /// The strategies of solve_static(), tried in order until one settles the
  /// pose (static_solver.cpp); each returns true when it did, and undoes
  /// what it tried otherwise.
  bool from_free_start(StaticPose& s);
  bool press_onto_stack(StaticPose& s);
  bool direct_move(StaticPose& s);
  bool lift_through_coarse_grid(StaticPose& s);
  bool stiffness_continuation(StaticPose& s);
  bool walk_at_full_stiffness(StaticPose& s);
  /// Continuation in λ ∈ [0, 1] of gravity and the corner's path, Newton to
  /// @p tol_final at the end, @p per_step iterations per step.
  bool continuation(StaticPose& s, double tol_final, int per_step);
  /// The pose converged: at rest under full gravity, its move remembered for
  /// the next pose's secant predictor. Returns its iterations.
  /// The first pose bound the state breaks (empty: none, or no bounds set).
  std::string breaks_pose_bounds(bool held) const;
  int settled(StaticPose& s);
  /// Back to the state the pose started from.
  void restore(StaticPose& s);
  /// A converged pose past the strain bound is refused (fail()).
  void check_strain(SpringSystem& sys);
  /// Runs the survey integrator until the sheet is at rest (integrators.cpp).
  int integrate(SpringSystem& sys, bool held, const Vec3& from, const Vec3& to);
  void set_corner(bool held, const Vec3& p);
  Vec3 corner_on_path(const Vec3& from, const Vec3& to, double t) const;
  [[noreturn]] void fail(const std::string& why);
  /// Back to the last valid state (x_good_ …) with the solver's scales reset.
  void back_to_good();
  void fill(Pose& out, int iterations) const;

  Integrator integrator_;
  StaticSolverSettings static_settings_;
  IntegratorSettings integrator_settings_;
  PaperStock stock_;
  bool survey_ = false;
  double dt_ = 0, tol_ = 0;
  int budget_ = 0;
  int corner_ = 0;
  std::unique_ptr<SpringSystem> held_, free_;
  Eigen::VectorXd rest_, x_, v_, x_good_, v_good_;
  solvers::ReusedFactorSolver solver_;
  std::function<void()> step_observer_;
  std::function<void(const Progress&)> progress_;  // set_progress()
  double progress_seconds_ = 1;
  /// The coarse model of coarse_lift() and coarse_change_predictor() (same kind
  /// and options), created on use.
  std::unique_ptr<SpringModel> coarse_;
  /// The Newton iteration of newton() (its scratch storage kept between calls).
  solvers::LevenbergMarquardt newton_;
  /// The corner target coarse_ is at rest with; none before its first pose,
  /// after a failed one and after reset().
  std::optional<Eigen::Vector3d> coarse_target_;
  double weight_ = 0;  ///< the page's total weight, N
  /// Gravity level the current state is at rest under (0 flat at rest, 1 after
  /// any pose): the static solver's load continuation starts from it.
  double gravity_level_ = 0, gravity_level_good_ = 0;
  /// The valid state before the last pose, for reject_pose().
  Eigen::VectorXd x_prev_good_, v_prev_good_;
  double gravity_level_prev_good_ = 0;
  /// The static solver's last pose: the state it started from and the corner's
  /// move, for the secant predictor of the next small move.
  Eigen::VectorXd x_before_;
  Eigen::Vector3d last_move_ = Eigen::Vector3d::Zero();
  double edge_load_ = 0;  ///< set_edge_load(), N
};

/// The base of a concrete mass-spring model @p M: it makes its own coarse
/// model, the same model on a coarser grid.
template <class M>
class SpringModelOf : public SpringModel {
 protected:
  using SpringModel::SpringModel;
  std::unique_ptr<SpringModel> make_coarse(const ModelOptions& o) const final {
    return std::make_unique<M>(o);
  }
};

}  // namespace pageturn::springs
