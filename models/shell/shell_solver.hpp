#pragma once
/// @file The assembled thin shell: sparse global assembly of the elements of
/// element.hpp on a ShellMesh, the boundary conditions (spine, support,
/// grabbed corner), gravity, and two solvers to the same equilibrium —
/// a static Newton method (fast) and the survey's Newmark integration (eq. 32–34).
///
/// Both solvers find a stationary point of one scalar function per solve:
///   static   Π(q) = U(q) − Rᵀx + Σ ½ k_c min(z_i, 0)²      (U: strain energy, eq. 37;
///            R: gravity by eq. 39 and point loads; the last term the stack support)
///   Newmark  Φ(q) = Π(q) + 2/Δh² ‖Δx − Δh ẋ − Δh²/4 ẍ‖²_M + c/Δh ‖Δx‖²_M − c ẋᵀMΔx,
/// whose stationarity conditions are exactly eq. 32 with eq. 33's trapezoidal
/// Newmark rule (β = ¼, γ = ½) and the survey's mass-proportional damping C = c M
/// (eq. 36 with κ = c ρ). Newton's tangent is the exact Hessian; where it is not
/// positive definite (a compressed page near buckling) a diagonal shift makes the
/// step a descent direction. Rotations per step are capped (0.5 rad) so each chart
/// stays small. Static solves are continuations (solve_static in the .cpp): the
/// grabbed corner's goal and a Newton homotopy move in stages, and when that is
/// not enough, the membrane and shear stiffness are stepped up from 10⁻⁴ to 1.
///
/// The grabbed corner is a prescribed displacement: the remaining gap to the goal
/// is imposed in the linear system (the free dofs follow it as the tangent says),
/// in stages of at most `max_substep` metres, halved when Newton fails.
///
/// Global matrices: Eigen's SparseMatrix (lower triangle), values scattered
/// through precomputed element→value indices; one symbolic analysis per pattern,
/// then a numeric profile LDLᵀ factorisation (models/solvers/skyline.hpp) per Newton
/// iteration. The Newton iteration is solvers::ChartNewton (the shell is its
/// ChartedSystem), the time rule solvers::NewmarkRule.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "models/shell/element.hpp"
#include "models/shell/mesh.hpp"
#include "models/solvers/chart_newton.hpp"
#include "models/solvers/newmark.hpp"

namespace pageturn::shell {

struct ShellProblem {
  double length = 0.15;  ///< along X, from the spine (m)
  double width = 0.22;   ///< along Y (m)
  int elements_x = 5, elements_y = 5;
  ShellMaterial material;
  double areal_density = 0.080;  ///< kg/m² (the stock's grammage)
  double gravity = 9.81;         ///< m/s², along −z (0: none)
  /// Spine X = 0: clamped fixes u, α and β (the director stays e_z, the tangent
  /// +x); hinged fixes u and α only, so the sheet turns freely about the spine.
  bool clamped = false;
  /// The stack beneath: unilateral support z ≥ 0 at every node, as a penalty
  /// k_c = (node weight)/contact_penetration.
  bool stack = false;
  double contact_penetration = 1e-6;  ///< m
};

struct SolveSettings {
  /// Converged when every free node's residual force is ≤ this (N) and its moment
  /// ≤ this × the element size (N·m).
  double force_tolerance = 1e-9;
  /// Newmark rest: every node's speed ≤ this (m/s).
  double speed_tolerance = 1e-6;
  int max_iterations = 500;   ///< Newton iterations (static) or time steps (Newmark)
  double max_substep = 0.02;  ///< m of prescribed-corner motion per load/time step
  double time_step = 0.02;    ///< Δh, s (Newmark; the survey's 20 ms)
  double damping = 0;         ///< c, 1/s (Newmark)
  /// Newmark parameters; eq. 33 is the trapezoidal rule β = ¼, γ = ½.
  double newmark_beta = 0.25, newmark_gamma = 0.5;
  /// Largest director rotation per Newton step (rad): keeps every chart small, so
  /// the second-order director expansion behind the tangent stays accurate.
  double max_rotation_step = 0.5;
  /// A Green membrane strain beyond this is not paper any more: divergence.
  double strain_bound = 0.05;
  /// Newton iterations of the direct attempt (enough when the pose barely changes).
  int direct_budget = 12;
  /// Newton iterations per continuation stage before the stage is halved.
  int stage_budget = 8;
  /// Membrane/shear stiffness factors of the stiffness continuation (solve_static),
  /// ×10 per stage from 1e-4: at 20 × 30 elements a ×100 jump to the real sheet
  /// fails most poses of a turn, and a softer start (1e-6) fails even at 10 × 10.
  std::array<double, 5> stiffness_schedule{1e-4, 1e-3, 1e-2, 1e-1, 1.0};
};

/// iterations counts Newton iterations (static) or time steps (Newmark);
/// residual is the largest free-node force residual at the end (N).
struct SolveReport : solvers::IterationReport {
  bool converged = false;
};

class ShellSolver {
 public:
  explicit ShellSolver(const ShellProblem& problem);

  const ShellMesh& mesh() const { return mesh_; }
  const ShellProblem& problem() const { return problem_; }
  int free_dof_count() const { return free_; }

  /// Back to the flat sheet at rest, at zero velocity.
  void reset();

  /// Current mid-surface node positions and unit directors.
  const std::vector<Eigen::Vector3d>& positions() const { return state_.x; }
  const std::vector<Eigen::Vector3d>& directors() const { return state_.d; }

  /// A dead point load on a node (N), in addition to gravity.
  void set_point_force(int node, const Eigen::Vector3d& force);
  void clear_point_forces();

  /// Prescribes the position of one node (its three translations; its rotations
  /// stay free): the grabbed corner. Only one node at a time.
  void set_prescribed(int node, const Eigen::Vector3d& goal);
  void clear_prescribed();

  /// A copy of the state (positions, directors, rates) to go back to.
  struct Snapshot {
    std::vector<Eigen::Vector3d> x, d, v, a, w, wd;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& s);

  /// Static equilibrium from the current state (warm start).
  SolveReport solve_static(const SolveSettings& settings);
  /// Newmark integration (eq. 33–34) from the current state until at rest: the
  /// grabbed corner moves toward its goal by at most max_substep per step of
  /// time_step; a step whose Newton iterations fail is retried at half the step
  /// (down to 1/64), and the step grows back after each success.
  SolveReport solve_dynamic(const SolveSettings& settings);

  /// Total potential Π at the current state.
  double energy() const;
  /// Largest principal-ish membrane Green strain max(|ε_xx|, |ε_yy|, |γ_xy|) over
  /// the quadrature points (for divergence detection).
  double max_membrane_strain() const;
  /// Weight of the sheet per node (N): total weight / node count.
  double node_weight() const { return node_weight_; }

  /// The tangent (Hessian of Π) over the free dofs at the current state, lower
  /// triangle, for tests.
  Eigen::SparseMatrix<double> tangent();

 private:
  struct State {
    std::vector<Eigen::Vector3d> x, d, ex, ey, theta;  // theta: rotation since step start
  };
  /// Newmark data of the current step: its rule and the start state's rates.
  /// The inertia + damping force is M (ẍ' + c ẋ') = M (k y + c p), with
  /// y = rule.offset(Δx, v, a), p = rule.carried(v, a), k = rule.stiffness():
  /// the gradient of ½ k ‖y‖²_M + c pᵀ M Δx.
  struct Inertia {
    bool on = false;
    solvers::NewmarkRule rule;
    std::vector<Eigen::Vector3d> x0, v0, a0, w0, wd0;  // positions, velocity, acceleration,
                                                       // angular velocity, its rate
  };

  /// Newton homotopy of the static solve: Π_λ = Π − (1 − λ) r₀ᵀΔq, with r₀ the
  /// residual at the start state q₀ (forces f₀, torques τ₀), so the start is an
  /// exact equilibrium at λ = 0 and the true problem is reached at λ = 1.
  struct Homotopy {
    double h = 0;  // 1 − λ
    std::vector<Eigen::Vector3d> x0, f0, t0;
  };

  double element_energy_at(const State& s, int e) const;
  double energy_of(const State& s) const;
  /// Assembles gradient (all dofs) and, if @p matrix, the free-free tangent into
  /// K_ and the prescribed coupling K_fp·gap into @p coupling (free dofs).
  double assemble(const State& s, Eigen::VectorXd& gradient, bool matrix,
                  const Eigen::Vector3d& gap, Eigen::VectorXd* coupling);
  void apply(State& s, const Eigen::VectorXd& step, double scale) const;
  bool continuation(const SolveSettings& st, SolveReport& report);
  bool newton(const Eigen::Vector3d* goal, const SolveSettings& st, SolveReport& report,
              int budget);
  /// The profile factor's candidate orderings (ChartedSystem::orderings).
  std::vector<std::vector<int>> orderings() const;
  double residual_norm(const Eigen::VectorXd& gradient, bool& ok, double tol) const;
  void build_pattern();
  bool finite_state(const State& s) const;

  ShellProblem problem_;
  ShellMesh mesh_;
  std::vector<ElementGeometry> geometry_;
  std::vector<Eigen::Matrix<double, kNodes, kNodes>> mass_;  // ρ_A ∫ w_a w_b dA
  std::vector<double> gravity_load_;                         // ρ_A g ∫ w_i dA (downward)
  std::vector<double> rotary_;                               // lumped ρ_A t²/12 · area share
  std::vector<Eigen::Vector3d> point_force_;
  double node_weight_ = 0, contact_k_ = 0, contact_damping_ = 0, element_size_ = 0;

  std::vector<int> dof_;  // node·5 + k → free index, −1 fixed, −2 prescribed
  int free_ = 0;
  int prescribed_ = -1;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();

  Eigen::SparseMatrix<double> K_;
  std::vector<int> scatter_;     // per element 40×40: value index in K_ or −1
  std::vector<int> diag_;        // per free dof: value index of its diagonal
  solvers::ChartNewton newton_;  // keeps its factor and shift across solves
  class Chart;                   // the shell as newton_'s ChartedSystem

  State state_;
  Inertia inertia_;
  Homotopy homotopy_;
  std::vector<Eigen::Vector3d> velocity_, acceleration_, omega_, omega_dot_;
};

}  // namespace pageturn::shell
