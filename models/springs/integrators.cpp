// The survey integrators of the mass-spring models: explicit Euler with the
// strain limit (§4.1), BDF2 (§4.2, Choi & Ko) and Newmark (§4.3), run until
// the sheet is at rest.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "models/core/mesh.hpp"
#include "models/solvers/forcing.hpp"
#include "models/springs/calibration.hpp"
#include "models/springs/spring_model.hpp"

namespace pageturn::springs {

namespace {

/// What a time step works on: the model's state and linear solver, and the
/// pose's drive of the corner. The members keep the model's names (x_, v_,
/// solver_) so that a step reads as the equations it implements.
struct StepContext {
  SpringSystem& sys;
  Eigen::VectorXd& x_;
  Eigen::VectorXd& v_;
  solvers::ReusedFactorSolver& solver_;
  double dt;
  double tol_;                                   ///< the model's rest tolerance
  double step_force;                             ///< what a step's linear solves must resolve, N
  double contact_band;                           ///< BDF2's (IntegratorSettings::bdf2_contact_band)
  std::function<void(int)> move_corner;          ///< the corner to where it is at step n
  std::function<void(const std::string&)> fail;  ///< SpringModel::fail (throws)
};

/// One survey integrator: advances the state by one time step. The loop
/// around it (SpringModel::integrate) drives the corner's ramp, decides rest
/// and detects divergence; a stepper keeps only its own history.
class Stepper {
 public:
  explicit Stepper(StepContext& c)
      : c_(c),
        sys(c.sys),
        x_(c.x_),
        v_(c.v_),
        solver_(c.solver_),
        dt(c.dt),
        fv(c.sys.free_vertices()),
        parts(c.sys.parts()),
        m(c.sys.mass_dofs()) {
    sys.gather(m, mr);
  }
  virtual ~Stepper() = default;
  Stepper(const Stepper&) = delete;
  Stepper& operator=(const Stepper&) = delete;
  /// Step @p n (from 1), @p g the energy gradient at the current positions.
  virtual void step(int n, Eigen::VectorXd& g) = 0;

 protected:
  void move_corner(int n) const { c_.move_corner(n); }
  void fail(const std::string& why) const { c_.fail(why); }

  StepContext& c_;
  SpringSystem& sys;
  Eigen::VectorXd& x_;
  Eigen::VectorXd& v_;
  solvers::ReusedFactorSolver& solver_;
  const double dt;
  const std::vector<int>& fv;
  const SpringParts& parts;
  const Eigen::VectorXd& m;
  Eigen::VectorXd mr;  ///< the masses on the free dofs
  Eigen::VectorXd fd;  ///< scratch: the damping force
};

/// Symplectic Euler with the strain limit (§4.1, spring-basic).
class ExplicitEuler final : public Stepper {
 public:
  using Stepper::Stepper;
  void step(int n, Eigen::VectorXd& g) override {
    // Eq. 7–8 (symplectic: position from the new velocity), then §4.1.2.
    sys.damping_force(v_, fd);
    for (int v : fv) {
      v_.segment<3>(3 * v) += dt * (fd.segment<3>(3 * v) - g.segment<3>(3 * v)) / parts.mass[v];
      x_.segment<3>(3 * v) += dt * v_.segment<3>(3 * v);
    }
    move_corner(n);
    sys.limit_strain(x_);
  }
};

/// BDF2 linearized once per step (§4.2, Choi & Ko; spring-bend).
class Bdf2 final : public Stepper {
 public:
  using Stepper::Stepper;
  void step(int n, Eigen::VectorXd& g) override {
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
      sys.set_contact_band(c_.contact_band);
      sys.assemble(x_, 1.0, dt, dt * dt, SpringSystem::Linearization::smooth_psd);
      sys.set_contact_band(0);
      hessian_times(1.0, dt, dt * dt, vr, hw);
      rhs = dt * (fr - dt * hw);
    } else {
      Eigen::VectorXd xpr, vpr;
      sys.gather(x_prev, xpr);
      sys.gather(v_prev, vpr);
      sys.set_contact_band(c_.contact_band);
      sys.assemble(x_, 1.0, 2 * dt / 3, 4 * dt * dt / 9, SpringSystem::Linearization::smooth_psd);
      sys.set_contact_band(0);
      w = (xr - xpr) / 3 + (2 * dt / 3) * vr;
      hessian_times(1.0, 2 * dt / 3, 4 * dt * dt / 9, w, hw);
      rhs = mr.cwiseProduct(vr - vpr) / 3 + (2 * dt / 3) * (fr - hw);
    }
    // The Jacobian is the smooth positive semi-definite one of
    // SpringSystem::Linearization::smooth_psd: the exact one is indefinite under
    // compression (a compressed bend spring's transverse term) and jumps
    // whenever a one-sided spring switches, which would make every step
    // refactorize; the forces F' are exact, so the rest state is the same.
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
  }

 private:
  // H·w on the free dofs from A = a·M + c·C + k·H: H w = (A w − a M w − c C w)/k.
  void hessian_times(double a, double c, double k, const Eigen::VectorXd& wr,
                     Eigen::VectorXd& out) {
    out = sys.matrix() * wr;
    tmp = Eigen::VectorXd::Zero(x_.size());
    sys.scatter_add(wr, tmp);
    Eigen::VectorXd cw;
    sys.damping_force(tmp, cw);  // −C w
    Eigen::VectorXd cwr;
    sys.gather(cw, cwr);
    out = (out - a * mr.cwiseProduct(wr) + c * cwr) / k;
  }
  Eigen::VectorXd fr, rhs, dv, w, tmp, x_prev, v_prev;
  bool have_prev = false;
};

/// Average-acceleration Newmark solved by inexact Newton (§4.3,
/// spring-dihedral).
class Newmark final : public Stepper {
 public:
  explicit Newmark(StepContext& c) : Stepper(c) {
    Eigen::VectorXd g;
    sys.gradient(x_, g);
    sys.damping_force(v_, fd);
    acc = Eigen::VectorXd::Zero(x_.size());  // fixed and massless ghost vertices: 0
    for (int v : fv) acc.segment<3>(3 * v) = (fd - g).segment<3>(3 * v) / parts.mass[v];
  }
  void step(int n, Eigen::VectorXd& g) override {
    // Average-acceleration Newmark (§4.3.2, β = ¼, γ = ½), solved by Newton:
    //   a'(p') = 4/Δh² (p' − p − Δh v) − a,  v' = v + Δh/2 (a + a'),
    //   R(p') = M a' − F(p', v') = 0,  ∂R/∂p' = 4/Δh² M + 2/Δh C + H.
    //
    // Newton's starting point: the quadratic extrapolation 3p − 3p₋₁ + p₋₂
    // of the last three positions of this run (p + Δh v for the first two
    // steps), not the Taylor predictor p + Δh v + ½Δh² a: on the stiff
    // membrane the acceleration term moves each vertex by its own ½Δh² a,
    // which stretches springs and starts Newton far from the answer; a smooth
    // path's extrapolation keeps lengths to third order, and a step needs about
    // half the Newton iterations. Same equations, same tolerance.
    //
    // The Jacobian is the positive definite one of the projected Hessian
    // (SpringSystem::Linearization::smooth_psd): Newton takes as many
    // iterations with it as with the exact Hessian (a hinge's dropped term is
    // θ ∇²θ, θ ~ h κ small on a fine grid), its assembly costs about a third of
    // the exact one (tools/spring_step_costs), and no indefinite first attempt
    // is wasted.
    //
    // Inexact Newton (Eisenstat & Walker 1996, choice 2): the k-th linear
    // solve only to a relative η_k = 0.9 (‖R_k‖/‖R_{k−1}‖)², safeguarded by
    // 0.9 η_{k−1}² when that is above 0.1, in [1e-8, 0.02] (η₀ = 0.02), or to
    // half the step's tolerance outright: early iterations do not pay for
    // digits the next linearization discards. η_max is 0.02, not a loose 0.5:
    // looser early solves cost more Newton iterations per step than their CG
    // iterations save.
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
    solvers::ForcingTerm forcing(1e-8, 0.02);
    for (int k = 0; k < 20; ++k) {
      for (int v : fv) {
        anew.segment<3>(3 * v) =
            4 / (dt * dt) *
                (x_.segment<3>(3 * v) - xp.segment<3>(3 * v) - dt * vp.segment<3>(3 * v)) -
            ap.segment<3>(3 * v);
        v_.segment<3>(3 * v) =
            vp.segment<3>(3 * v) + 0.5 * dt * (ap.segment<3>(3 * v) + anew.segment<3>(3 * v));
      }
      sys.gradient(x_, g);
      sys.damping_force(v_, fd);
      Eigen::VectorXd full = m.cwiseProduct(anew) + g - fd;
      if (!full.allFinite()) fail("non-finite Newmark residual");
      const double res = sys.relative_residual(full);
      if (res <= std::max(0.1 * c_.tol_, 1e-9)) break;
      solver_.tolerance = forcing.next(res);
      solver_.absolute_tolerance = 0.5 * c_.step_force;
      sys.gather(full, r);
      sys.assemble(x_, 4 / (dt * dt), 2 / dt, 1.0, SpringSystem::Linearization::smooth_psd);
      dv.setZero(r.size());
      if (!solver_.solve(sys.matrix(), -r, dv)) fail("Newmark system not positive definite");
      sys.scatter_add(dv, x_);
    }
    acc = anew;
  }

 private:
  Eigen::VectorXd acc, xp, vp, ap, dv;
  Eigen::VectorXd x_back1, x_back2;  ///< the positions one and two steps back
  int history = 0;
};

}  // namespace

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
      t = (double(k - 1) + (l1 > l0 ? (target - l0) / (l1 - l0) : 1.0)) / kPathSamples;
    }
    const Vec3 c = t >= 1.0 ? to : corner_on_path(from, to, t);
    const Eigen::Vector3d old = x_.segment<3>(3 * corner_);
    set_corner(true, c);
    v_.segment<3>(3 * corner_) = (x_.segment<3>(3 * corner_) - old) / dt;
  };
  StepContext ctx{sys,         x_,
                  v_,          solver_,
                  dt,          tol_,
                  step_force,  integrator_settings_.bdf2_contact_band,
                  move_corner, [this](const std::string& why) { fail(why); }};
  std::unique_ptr<Stepper> stepper;
  switch (integrator_) {
    case Integrator::explicit_euler: stepper = std::make_unique<ExplicitEuler>(ctx); break;
    case Integrator::bdf2: stepper = std::make_unique<Bdf2>(ctx); break;
    case Integrator::newmark: stepper = std::make_unique<Newmark>(ctx); break;
  }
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
  }
  fail("not at rest to tolerance " + std::to_string(tol_) + " after " + std::to_string(budget_) +
       " steps of " + std::to_string(dt) + " s");
}

}  // namespace pageturn::springs
