#include "models/shell/shell_solver.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "models/solvers/continuation.hpp"

namespace pageturn::shell {

namespace {

using Vec3 = Eigen::Vector3d;

constexpr int kFixed = -1;
constexpr int kPrescribed = -2;
}  // namespace

ShellSolver::ShellSolver(const ShellProblem& problem)
    : problem_(problem),
      mesh_(problem.length, problem.width, problem.elements_x, problem.elements_y) {
  const int n = mesh_.node_count();
  geometry_.resize(mesh_.element_count());
  mass_.resize(mesh_.element_count());
  gravity_load_.assign(n, 0.0);
  rotary_.assign(n, 0.0);
  point_force_.assign(n, Vec3::Zero());
  const double rho = problem.areal_density, t = problem.material.thickness;
  for (int e = 0; e < mesh_.element_count(); ++e) {
    std::array<Eigen::Vector2d, kNodes> X;
    for (int a = 0; a < kNodes; ++a) X[a] = mesh_.rest(mesh_.element(e)[a]);
    [[maybe_unused]] const bool ok = make_geometry(X, geometry_[e]);
    assert(ok);
    mass_[e] = rho * mass_integrals(geometry_[e]);
    const auto load = load_integrals(geometry_[e]);
    const double area =
        (problem.length / problem.elements_x) * (problem.width / problem.elements_y);
    for (int a = 0; a < kNodes; ++a) {
      const int node = mesh_.element(e)[a];
      gravity_load_[node] += rho * problem.gravity * load[a];
      // Rotary inertia ρ t²/12 per area (eq. 35's ζ² term), lumped in equal shares.
      rotary_[node] += rho * t * t / 12.0 * area / kNodes;
    }
  }
  const double total_weight = rho * problem.gravity * problem.length * problem.width;
  node_weight_ = total_weight / n;
  element_size_ = std::min(problem.length / problem.elements_x, problem.width / problem.elements_y);
  contact_k_ = (node_weight_ > 0 ? node_weight_ : 1e-6) / problem.contact_penetration;
  contact_damping_ = 2 * std::sqrt(contact_k_ * rho * problem.length * problem.width / n);

  dof_.assign(static_cast<std::size_t>(n) * kDofsPerNode, 0);
  build_pattern();
  reset();
}

void ShellSolver::reset() {
  const int n = mesh_.node_count();
  state_.x.resize(n);
  state_.d.assign(n, Vec3::UnitZ());
  state_.ex.resize(n);
  state_.ey.resize(n);
  state_.theta.assign(n, Vec3::Zero());
  for (int i = 0; i < n; ++i) {
    state_.x[i] = Vec3(mesh_.rest(i).x(), mesh_.rest(i).y(), 0);
    node_axes(state_.d[i], state_.ex[i], state_.ey[i]);
  }
  velocity_.assign(n, Vec3::Zero());
  acceleration_.assign(n, Vec3::Zero());
  omega_.assign(n, Vec3::Zero());
  omega_dot_.assign(n, Vec3::Zero());
}

ShellSolver::Snapshot ShellSolver::snapshot() const {
  return {state_.x, state_.d, velocity_, acceleration_, omega_, omega_dot_};
}

void ShellSolver::restore(const Snapshot& s) {
  state_.x = s.x;
  state_.d = s.d;
  for (int i = 0; i < mesh_.node_count(); ++i) node_axes(state_.d[i], state_.ex[i], state_.ey[i]);
  std::fill(state_.theta.begin(), state_.theta.end(), Vec3::Zero());
  velocity_ = s.v;
  acceleration_ = s.a;
  omega_ = s.w;
  omega_dot_ = s.wd;
}

void ShellSolver::set_point_force(int node, const Vec3& force) { point_force_.at(node) = force; }
void ShellSolver::clear_point_forces() {
  std::fill(point_force_.begin(), point_force_.end(), Vec3::Zero());
}

void ShellSolver::set_prescribed(int node, const Vec3& goal) {
  assert(node >= 0 && node < mesh_.node_count());
  if (node != prescribed_) {
    prescribed_ = node;
    build_pattern();
  }
  goal_ = goal;
}

void ShellSolver::clear_prescribed() {
  if (prescribed_ < 0) return;
  prescribed_ = -1;
  build_pattern();
}

/// Numbers the free dofs and builds the sparse pattern of the free–free tangent
/// (lower triangle) with, per element, the value index of every entry.
void ShellSolver::build_pattern() {
  const int n = mesh_.node_count();
  free_ = 0;
  for (int i = 0; i < n; ++i) {
    const bool spine = mesh_.lattice_of(i)[0] == 0;
    for (int k = 0; k < kDofsPerNode; ++k) {
      int& d = dof_[static_cast<std::size_t>(i) * kDofsPerNode + k];
      if (spine && (k < 3 || k == 3 || (k == 4 && problem_.clamped))) {
        d = kFixed;  // u and α always; β too when clamped
      } else if (i == prescribed_ && k < 3) {
        d = kPrescribed;
      } else {
        d = free_++;
      }
    }
  }
  // Every (element, a, b) whose global entry (ra, cb) is stored: both dofs free,
  // lower triangle.
  auto for_each_stored_pair = [&](auto&& f) {
    for (int e = 0; e < mesh_.element_count(); ++e) {
      const auto& nodes = mesh_.element(e);
      for (int a = 0; a < kElementDofs; ++a) {
        const int ra = dof_[nodes[a / kDofsPerNode] * kDofsPerNode + a % kDofsPerNode];
        if (ra < 0) continue;
        for (int b = 0; b < kElementDofs; ++b) {
          const int cb = dof_[nodes[b / kDofsPerNode] * kDofsPerNode + b % kDofsPerNode];
          if (cb < 0 || ra < cb) continue;
          f(e, a, b, ra, cb);
        }
      }
    }
  };
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(mesh_.element_count()) * 820);
  for_each_stored_pair([&](int, int, int, int ra, int cb) { trip.emplace_back(ra, cb, 0.0); });
  for (int k = 0; k < free_; ++k) trip.emplace_back(k, k, 0.0);
  K_.resize(free_, free_);
  K_.setFromTriplets(trip.begin(), trip.end());
  K_.makeCompressed();
  auto index_of = [&](int r, int c) {
    const int* inner = K_.innerIndexPtr();
    const int begin = K_.outerIndexPtr()[c], end = K_.outerIndexPtr()[c + 1];
    const int* p = std::lower_bound(inner + begin, inner + end, r);
    assert(p != inner + end && *p == r);
    return static_cast<int>(p - inner);
  };
  scatter_.assign(static_cast<std::size_t>(mesh_.element_count()) * kElementDofs * kElementDofs,
                  -1);
  for_each_stored_pair([&](int e, int a, int b, int ra, int cb) {
    scatter_[(static_cast<std::size_t>(e) * kElementDofs + a) * kElementDofs + b] =
        index_of(ra, cb);
  });
  diag_.resize(free_);
  for (int k = 0; k < free_; ++k) diag_[k] = index_of(k, k);
  newton_.pattern_changed();
}

double ShellSolver::element_energy_at(const State& s, int e) const {
  ElementState es;
  const auto& nodes = mesh_.element(e);
  for (int a = 0; a < kNodes; ++a) {
    es.x[a] = s.x[nodes[a]];
    es.d[a] = s.d[nodes[a]];
  }
  double energy = element_energy(geometry_[e].stiffness, problem_.material, es);
  if (inertia_.on) {
    // Φ's inertia and damping terms (Inertia::y, p, k), element-wise.
    const Inertia& in = inertia_;
    Eigen::Matrix<double, kNodes, 3> y, dx, p;
    for (int a = 0; a < kNodes; ++a) {
      const int i = nodes[a];
      dx.row(a) = (s.x[i] - in.x0[i]).transpose();
      y.row(a) = in.rule.offset(s.x[i] - in.x0[i], in.v0[i], in.a0[i]).transpose();
      p.row(a) = in.rule.carried(in.v0[i], in.a0[i]).transpose();
    }
    const auto& M = mass_[e];
    energy += 0.5 * in.rule.stiffness() * (y.transpose() * M * y).trace() +
              in.rule.c * (p.transpose() * M * dx).trace();
  }
  return energy;
}

double ShellSolver::energy_of(const State& s) const {
  double energy = 0;
  for (int e = 0; e < mesh_.element_count(); ++e) energy += element_energy_at(s, e);
  for (int i = 0; i < mesh_.node_count(); ++i) {
    energy += gravity_load_[i] * s.x[i].z() - point_force_[i].dot(s.x[i]);
    if (problem_.stack && s.x[i].z() < 0) energy += 0.5 * contact_k_ * s.x[i].z() * s.x[i].z();
    if (homotopy_.h > 0)
      energy -= homotopy_.h *
                (homotopy_.f0[i].dot(s.x[i] - homotopy_.x0[i]) + homotopy_.t0[i].dot(s.theta[i]));
    if (inertia_.on && problem_.stack && inertia_.x0[i].z() < 0) {
      // Contact dashpot c_k ẋ'_z on nodes in contact at the step's start (see
      // assemble); the active set is fixed per step so that Φ stays smooth.
      const Inertia& in = inertia_;
      const double yz = in.rule.offset(s.x[i] - in.x0[i], in.v0[i], in.a0[i]).z();
      const double pz = in.rule.carried(in.v0[i], in.a0[i]).z();
      energy += contact_damping_ * (pz * (s.x[i].z() - in.x0[i].z()) +
                                    in.rule.gamma / (2 * in.rule.beta * in.rule.dt) * yz * yz);
    }
    if (inertia_.on) {
      const Inertia& in = inertia_;
      const Vec3 y = in.rule.offset(s.theta[i], in.w0[i], in.wd0[i]);
      energy += rotary_[i] * (0.5 * in.rule.stiffness() * y.squaredNorm() +
                              in.rule.c * in.rule.carried(in.w0[i], in.wd0[i]).dot(s.theta[i]));
    }
  }
  return energy;
}

double ShellSolver::energy() const { return energy_of(state_); }

double ShellSolver::assemble(const State& s, Eigen::VectorXd& gradient, bool matrix,
                             const Vec3& gap, Eigen::VectorXd* coupling) {
  const int n = mesh_.node_count();
  gradient.setZero(static_cast<Eigen::Index>(n) * kDofsPerNode);
  if (matrix) std::fill(K_.valuePtr(), K_.valuePtr() + K_.nonZeros(), 0.0);
  if (coupling) coupling->setZero(free_);
  double energy = 0;
  ElementState es;
  ElementVector g;
  ElementMatrix H;
  const Inertia& in = inertia_;
  const double mcoef = in.on ? in.rule.stiffness() : 0.0;
  for (int e = 0; e < mesh_.element_count(); ++e) {
    const auto& nodes = mesh_.element(e);
    for (int a = 0; a < kNodes; ++a) {
      const int i = nodes[a];
      es.x[a] = s.x[i];
      es.d[a] = s.d[i];
      es.ex[a] = s.ex[i];
      es.ey[a] = s.ey[i];
    }
    // The Hessian only when it is used (the tangent, or the prescribed coupling).
    const bool need_h = matrix || coupling;
    energy += need_h ? element_energy_gradient_hessian(geometry_[e].stiffness, problem_.material,
                                                       es, g, H)
                     : element_energy_gradient(geometry_[e].stiffness, problem_.material, es, g);
    if (inertia_.on) {
      // ∂Φ/∂x_a = Σ_b M_ab (ẍ'_b + c ẋ'_b) = Σ_b M_ab (k y_b + c p_b); Hessian k M.
      const auto& M = mass_[e];
      Eigen::Matrix<double, kNodes, 3> f;
      for (int a = 0; a < kNodes; ++a) {
        const int i = nodes[a];
        f.row(a) = (in.rule.stiffness() * in.rule.offset(s.x[i] - in.x0[i], in.v0[i], in.a0[i]) +
                    in.rule.c * in.rule.carried(in.v0[i], in.a0[i]))
                       .transpose();
      }
      const Eigen::Matrix<double, kNodes, 3> Mf = M * f;
      for (int a = 0; a < kNodes; ++a) {
        g.segment<3>(kDofsPerNode * a) += Mf.row(a).transpose();
        if (!need_h) continue;
        for (int b = 0; b < kNodes; ++b)
          for (int r = 0; r < 3; ++r)
            H(kDofsPerNode * a + r, kDofsPerNode * b + r) += mcoef * M(a, b);
      }
    }
    for (int a = 0; a < kElementDofs; ++a)
      gradient[nodes[a / kDofsPerNode] * kDofsPerNode + a % kDofsPerNode] += g[a];
    if (!matrix) continue;
    const int* sc = scatter_.data() + static_cast<std::size_t>(e) * kElementDofs * kElementDofs;
    double* val = K_.valuePtr();
    for (int a = 0; a < kElementDofs; ++a) {
      const int* row = sc + a * kElementDofs;
      for (int b = 0; b < kElementDofs; ++b)
        if (row[b] >= 0) val[row[b]] += H(a, b);
    }
    if (coupling && prescribed_ >= 0) {
      // K_fp · gap for this element's free rows and the prescribed node's columns.
      for (int b = 0; b < kNodes; ++b) {
        if (nodes[b] != prescribed_) continue;
        for (int a = 0; a < kElementDofs; ++a) {
          const int ra = dof_[nodes[a / kDofsPerNode] * kDofsPerNode + a % kDofsPerNode];
          if (ra < 0) continue;
          (*coupling)[ra] += H.block<1, 3>(a, kDofsPerNode * b).dot(gap);
        }
      }
    }
  }
  // Node terms: gravity, point loads, stack contact, rotary inertia.
  for (int i = 0; i < n; ++i) {
    const int o = i * kDofsPerNode;
    energy += gravity_load_[i] * s.x[i].z() - point_force_[i].dot(s.x[i]);
    gradient[o + 2] += gravity_load_[i];
    gradient.segment<3>(o) -= point_force_[i];
    if (problem_.stack && s.x[i].z() < 0) {
      energy += 0.5 * contact_k_ * s.x[i].z() * s.x[i].z();
      gradient[o + 2] += contact_k_ * s.x[i].z();
      if (matrix && dof_[o + 2] >= 0) K_.valuePtr()[diag_[dof_[o + 2]]] += contact_k_;
    }
    if (homotopy_.h > 0) {
      const double h = homotopy_.h;
      energy -=
          h * (homotopy_.f0[i].dot(s.x[i] - homotopy_.x0[i]) + homotopy_.t0[i].dot(s.theta[i]));
      gradient.segment<3>(o) -= h * homotopy_.f0[i];
      gradient[o + 3] -= h * s.ex[i].dot(homotopy_.t0[i]);
      gradient[o + 4] -= h * s.ey[i].dot(homotopy_.t0[i]);
    }
    if (inertia_.on && problem_.stack && inertia_.x0[i].z() < 0) {
      // Paper landing on paper does not bounce: a critically damped dashpot
      // c_k = 2√(k_c m) acts with the contact penalty in Newmark (without it the
      // page chatters on the stack and never comes to rest).
      const double yz = in.rule.offset(s.x[i] - in.x0[i], in.v0[i], in.a0[i]).z();
      const double pz = in.rule.carried(in.v0[i], in.a0[i]).z();
      gradient[o + 2] += contact_damping_ * (pz + in.rule.gamma / (in.rule.beta * in.rule.dt) * yz);
      if (matrix && dof_[o + 2] >= 0)
        K_.valuePtr()[diag_[dof_[o + 2]]] +=
            contact_damping_ * in.rule.gamma / (in.rule.beta * in.rule.dt);
    }
    if (inertia_.on) {
      const double I = rotary_[i];
      const Vec3 torque =
          I * (in.rule.stiffness() * in.rule.offset(s.theta[i], in.w0[i], in.wd0[i]) +
               in.rule.c * in.rule.carried(in.w0[i], in.wd0[i]));
      // Rotation dofs: θ = α x̂ + β ŷ, so ∂/∂α = x̂·τ, ∂/∂β = ŷ·τ.
      gradient[o + 3] += s.ex[i].dot(torque);
      gradient[o + 4] += s.ey[i].dot(torque);
      if (matrix) {
        for (int k = 3; k < 5; ++k)
          if (dof_[o + k] >= 0) K_.valuePtr()[diag_[dof_[o + k]]] += mcoef * I;
      }
    }
  }
  return energy;
}

void ShellSolver::apply(State& s, const Eigen::VectorXd& step, double scale) const {
  for (int i = 0; i < mesh_.node_count(); ++i) {
    const int o = i * kDofsPerNode;
    s.x[i] += scale * step.segment<3>(o);
    const Vec3 theta = scale * (step[o + 3] * s.ex[i] + step[o + 4] * s.ey[i]);
    if (theta.squaredNorm() > 0) {
      s.d[i] = rotate(s.d[i], theta).normalized();
      node_axes(s.d[i], s.ex[i], s.ey[i]);
      s.theta[i] += theta;
    }
  }
}

bool ShellSolver::finite_state(const State& s) const {
  for (int i = 0; i < mesh_.node_count(); ++i)
    if (!s.x[i].allFinite() || !s.d[i].allFinite()) return false;
  return true;
}

double ShellSolver::residual_norm(const Eigen::VectorXd& gradient, bool& ok, double tol) const {
  double worst = 0;
  ok = true;
  for (int i = 0; i < mesh_.node_count(); ++i) {
    const int o = i * kDofsPerNode;
    Vec3 f = Vec3::Zero();
    double m = 0;
    for (int k = 0; k < 3; ++k)
      if (dof_[o + k] >= 0) f[k] = gradient[o + k];
    for (int k = 3; k < 5; ++k)
      if (dof_[o + k] >= 0) m = std::max(m, std::abs(gradient[o + k]));
    worst = std::max(worst, f.norm());
    if (f.norm() > tol || m > tol * element_size_) ok = false;
  }
  if (!std::isfinite(worst)) ok = false;
  return worst;
}

/// The profile factor's ordering: the free dofs node by node, the nodes row by
/// row of the mesh's lattice along its shorter side (a band of about two node
/// rows): both directions are candidates, the factor takes the smaller envelope.
std::vector<std::vector<int>> ShellSolver::orderings() const {
  const int n = mesh_.node_count();
  std::vector<std::vector<int>> out;
  for (int across = 0; across < 2; ++across) {
    std::vector<int> nodes(n);
    for (int i = 0; i < n; ++i) nodes[i] = i;
    std::stable_sort(nodes.begin(), nodes.end(), [&](int a, int b) {
      const auto la = mesh_.lattice_of(a), lb = mesh_.lattice_of(b);
      return across ? std::pair(la[0], la[1]) < std::pair(lb[0], lb[1])
                    : std::pair(la[1], la[0]) < std::pair(lb[1], lb[0]);
    });
    std::vector<int>& order = out.emplace_back();
    order.reserve(free_);
    for (int node : nodes)
      for (int k = 0; k < kDofsPerNode; ++k)
        if (const int d = dof_[static_cast<std::size_t>(node) * kDofsPerNode + k]; d >= 0)
          order.push_back(d);
  }
  return out;
}

/// The shell as ChartNewton sees it: the state's gradient and tangent over the
/// free dofs, the grabbed corner's remaining gap to @p goal imposed in the
/// linear system (the free dofs follow it as the tangent says), and steps
/// taken by rotating the directors, capped at max_rotation_step.
class ShellSolver::Chart final : public solvers::ChartedSystem {
 public:
  Chart(ShellSolver& shell, const Vec3* goal, const SolveSettings& st)
      : shell_(shell), goal_(goal), st_(st) {}

  bool moving() override {
    gap_ = Vec3::Zero();
    if (goal_ && shell_.prescribed_ >= 0) gap_ = *goal_ - shell_.state_.x[shell_.prescribed_];
    return gap_.norm() > 1e-12 * shell_.problem_.length;
  }
  double assemble(bool tangent, bool coupling, Eigen::VectorXd& rhs) override {
    double energy =
        shell_.assemble(shell_.state_, gradient_, tangent, gap_, coupling ? &coupling_ : nullptr);
    if (shell_.inertia_.on) energy = shell_.energy_of(shell_.state_);  // with Φ's inertia terms
    rhs.resize(shell_.free_);
    for (int i = 0; i < shell_.mesh_.node_count(); ++i)
      for (int k = 0; k < kDofsPerNode; ++k) {
        const int d = shell_.dof_[i * kDofsPerNode + k];
        if (d >= 0) rhs[d] = -gradient_[i * kDofsPerNode + k];
      }
    if (coupling) rhs -= coupling_;
    return energy;
  }
  double residual(double tol, bool& converged) const override {
    return shell_.residual_norm(gradient_, converged, tol);
  }
  const Eigen::SparseMatrix<double>& tangent() const override { return shell_.K_; }
  std::vector<std::vector<int>> orderings() const override { return shell_.orderings(); }
  bool take_step(const Eigen::VectorXd& df, std::string& why) override {
    step_.setZero(gradient_.size());
    double max_rot = 0;
    for (int i = 0; i < shell_.mesh_.node_count(); ++i)
      for (int k = 0; k < kDofsPerNode; ++k) {
        const int d = shell_.dof_[i * kDofsPerNode + k];
        if (d >= 0) step_[i * kDofsPerNode + k] = df[d];
        if (d == kPrescribed && k < 3) step_[i * kDofsPerNode + k] = gap_[k];
        if (k >= 3) max_rot = std::max(max_rot, std::abs(step_[i * kDofsPerNode + k]));
      }
    if (!step_.allFinite()) {
      why = "non-finite Newton step";
      return false;
    }
    const double scale = max_rot > st_.max_rotation_step ? st_.max_rotation_step / max_rot : 1.0;
    State trial = shell_.state_;
    shell_.apply(trial, step_, scale);
    if (!shell_.finite_state(trial)) {
      why = "non-finite state";
      return false;
    }
    shell_.state_ = std::move(trial);
    return true;
  }

 private:
  ShellSolver& shell_;
  const Vec3* goal_;
  const SolveSettings& st_;
  Vec3 gap_ = Vec3::Zero();
  Eigen::VectorXd gradient_, coupling_, step_;
};

bool ShellSolver::newton(const Vec3* goal, const SolveSettings& st, SolveReport& report,
                         int budget) {
  Chart chart(*this, goal, st);
  return newton_.solve(chart, st.force_tolerance, budget, report);
}

/// Continuation in λ ∈ [0, 1]: the corner's goal moves from where it is to where it
/// must go, and the Newton homotopy (Homotopy) fades the start state's residual
/// out, so every stage starts next to its solution. Stages grow ×1.5 after a
/// success and halve after a failure (the state goes back to the last stage).
bool ShellSolver::continuation(const SolveSettings& st, SolveReport& report) {
  const int n = mesh_.node_count();
  for (auto& t : state_.theta) t.setZero();
  const Vec3 start = prescribed_ >= 0 ? state_.x[prescribed_] : Vec3::Zero();
  const Vec3 total = prescribed_ >= 0 ? Vec3(goal_ - start) : Vec3::Zero();
  {
    // Start residual r₀ over the free dofs (gap 0: the corner where it is).
    homotopy_.h = 0;
    Eigen::VectorXd g;
    assemble(state_, g, false, Vec3::Zero(), nullptr);
    homotopy_.x0 = state_.x;
    homotopy_.f0.assign(n, Vec3::Zero());
    homotopy_.t0.assign(n, Vec3::Zero());
    for (int i = 0; i < n; ++i) {
      const int o = i * kDofsPerNode;
      for (int k = 0; k < 3; ++k)
        if (dof_[o + k] >= 0) homotopy_.f0[i][k] = g[o + k];
      const double ra = dof_[o + 3] >= 0 ? g[o + 3] : 0.0, rb = dof_[o + 4] >= 0 ? g[o + 4] : 0.0;
      homotopy_.t0[i] = ra * state_.ex[i] + rb * state_.ey[i];
    }
  }
  auto left = [&] { return std::max(0, st.max_iterations - report.iterations); };
  SolveSettings loose = st;
  loose.force_tolerance = 100 * st.force_tolerance;
  const solvers::Continuation path{
      total.norm() > 0 ? std::min(1.0, st.max_substep / total.norm()) : 1.0, 1.0, 1.5, 1e-3};
  const solvers::ContinuationEnd end = path.run([&](double, double next) {
    const Vec3 goal = start + next * total;
    const State saved = state_;
    report.message.clear();
    if (left() == 0) {
      report.message = "iteration budget exhausted";
      return solvers::StepOutcome::stop;
    }
    homotopy_.h = 1.0 - next;
    const bool last = next >= 1.0;
    if (newton(prescribed_ >= 0 ? &goal : nullptr, last ? st : loose, report,
               std::min(left(), last ? 40 : st.stage_budget)))
      return solvers::StepOutcome::converged;
    state_ = saved;
    return solvers::StepOutcome::failed;
  });
  if (end == solvers::ContinuationEnd::stalled) report.message = "continuation failed";
  homotopy_.h = 0;
  for (auto& t : state_.theta) t.setZero();
  return end == solvers::ContinuationEnd::reached;
}

/// First a direct continuation with the real sheet. If that fails (a large change
/// of shape: the first free pose, a large corner move), a stiffness continuation:
/// the membrane and shear stiffness, 10⁴–10⁶ times the bending stiffness of paper,
/// make Newton's linear predictor stretch the sheet by ½θ² for a rotation θ, and
/// its steps collapse. Solving first with them scaled down (10⁻⁴ … 1, each stage
/// warm-started from the previous) takes the large rotations where Newton is well
/// behaved; the last stage is the real sheet, so the answer is its equilibrium.
SolveReport ShellSolver::solve_static(const SolveSettings& st) {
  SolveReport report;
  const State backup = state_;
  inertia_.on = false;
  const double real_scale = problem_.material.stiff_scale;
  auto fail = [&](const std::string& why) {
    state_ = backup;
    problem_.material.stiff_scale = real_scale;
    report.converged = false;
    if (report.message.empty()) report.message = why;
    return report;
  };
  // The direct attempt only pays when the corner moves little: a large corner
  // move needs the stiffness continuation, and a direct attempt first only adds
  // its iterations.
  const bool small_move =
      prescribed_ < 0 || (goal_ - state_.x[prescribed_]).norm() <= 0.5 * st.max_substep;
  SolveSettings direct = st;
  direct.max_iterations = std::min(st.max_iterations, st.direct_budget);
  bool ok = small_move && continuation(direct, report);
  if (!ok) {
    state_ = backup;
    for (double s : st.stiffness_schedule) {
      problem_.material.stiff_scale = real_scale * s;
      SolveSettings stage = st;
      // Intermediate stages only need to be near their equilibrium, which the
      // next stage starts from: iterations that tighten them are wasted.
      if (s < 1.0) stage.force_tolerance = 1e4 * st.force_tolerance;
      ok = continuation(stage, report);
      if (!ok) break;
    }
    problem_.material.stiff_scale = real_scale;
  }
  if (!ok) return fail("continuation failed");
  if (max_membrane_strain() > st.strain_bound) return fail("membrane strain past its bound");
  report.converged = true;
  report.message.clear();
  return report;
}

SolveReport ShellSolver::solve_dynamic(const SolveSettings& st) {
  SolveReport report;
  const State backup = state_;
  const auto v_backup = velocity_, a_backup = acceleration_, w_backup = omega_,
             wd_backup = omega_dot_;
  auto fail = [&](const std::string& why) {
    state_ = backup;
    velocity_ = v_backup;
    acceleration_ = a_backup;
    omega_ = w_backup;
    omega_dot_ = wd_backup;
    inertia_.on = false;
    report.converged = false;
    if (report.message.empty()) report.message = why;
    return report;
  };
  // The survey's step Δh, halved for a step whose Newton iterations fail (the
  // step is retried from its start) and grown back ×2 after each success.
  double dt = st.time_step;
  const int n = mesh_.node_count();
  int steps = 0;
  Eigen::VectorXd gradient;
  SolveReport inner;
  while (steps < st.max_iterations) {
    const State step_start = state_;
    inertia_.on = true;
    inertia_.rule.dt = dt;
    inertia_.rule.c = st.damping;
    inertia_.rule.beta = st.newmark_beta;
    inertia_.rule.gamma = st.newmark_gamma;
    inertia_.x0 = state_.x;
    inertia_.v0 = velocity_;
    inertia_.a0 = acceleration_;
    inertia_.w0 = omega_;
    inertia_.wd0 = omega_dot_;
    for (auto& t : state_.theta) t.setZero();
    Vec3 goal = Vec3::Zero();
    bool has_goal = prescribed_ >= 0;
    if (has_goal) {
      // The corner moves toward its goal at most max_substep per time step.
      const Vec3 gap = goal_ - state_.x[prescribed_];
      const double reach = st.max_substep * dt / st.time_step;
      goal = state_.x[prescribed_] + (gap.norm() > reach ? reach / gap.norm() : 1.0) * gap;
    }
    inner.message.clear();
    if (!newton(has_goal ? &goal : nullptr, st, inner, 40)) {
      state_ = step_start;
      dt *= 0.5;
      if (dt >= st.time_step / 64) continue;
      report.iterations = steps;
      report.factorizations += inner.factorizations;
      report.message = "Newmark step: " + inner.message;
      return fail(report.message);
    }
    report.factorizations += inner.factorizations;
    inner.factorizations = 0;
    // Eq. 33 (general β, γ): new acceleration and velocity from the converged step.
    double speed = 0;
    for (int i = 0; i < n; ++i) {
      const Inertia& in = inertia_;
      in.rule.advance(state_.x[i] - in.x0[i], in.v0[i], in.a0[i], velocity_[i], acceleration_[i]);
      in.rule.advance(state_.theta[i], in.w0[i], in.wd0[i], omega_[i], omega_dot_[i]);
      speed = std::max(speed, velocity_[i].norm());
    }
    ++steps;
    dt = std::min(st.time_step, 2 * dt);
    if (!finite_state(state_) || max_membrane_strain() > st.strain_bound)
      return fail("Newmark diverged");
    // At rest: the static residual (no inertia) is within tolerance, the corner has
    // reached its goal and nothing moves.
    inertia_.on = false;
    assemble(state_, gradient, false, Vec3::Zero(), nullptr);
    bool ok = false;
    report.residual = residual_norm(gradient, ok, st.force_tolerance);
    const bool arrived =
        !has_goal || (goal_ - state_.x[prescribed_]).norm() < 1e-12 * problem_.length;
    if (ok && arrived && speed <= st.speed_tolerance) {
      report.converged = true;
      report.iterations = steps;
      for (auto& t : state_.theta) t.setZero();
      return report;
    }
  }
  report.iterations = steps;
  return fail("Newmark did not come to rest within its budget");
}

double ShellSolver::max_membrane_strain() const {
  double worst = 0;
  ElementState es;
  for (int e = 0; e < mesh_.element_count(); ++e) {
    const auto& nodes = mesh_.element(e);
    for (int a = 0; a < kNodes; ++a) {
      es.x[a] = state_.x[nodes[a]];
      es.d[a] = state_.d[nodes[a]];
    }
    for (const auto& s : geometry_[e].stiffness) {
      const auto eps = strains(s, es);
      worst = std::max({worst, std::abs(eps[0]), std::abs(eps[1]), std::abs(eps[2])});
    }
  }
  return std::isfinite(worst) ? worst : 1e300;
}

Eigen::SparseMatrix<double> ShellSolver::tangent() {
  Eigen::VectorXd g;
  inertia_.on = false;
  assemble(state_, g, true, Eigen::Vector3d::Zero(), nullptr);
  return K_;
}

}  // namespace pageturn::shell
