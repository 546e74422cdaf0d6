#include "models/solvers/steppers.hpp"

#include <algorithm>

#include "models/solvers/forcing.hpp"
#include "models/solvers/newmark.hpp"

namespace pageturn::solvers {

namespace {

/// Symplectic Euler with the strain limit (§4.1, spring-basic).
class ExplicitEuler final : public Stepper {
 public:
  using Stepper::Stepper;
  void step(int n, Eigen::VectorXd& g) override {
    // Eq. 7–8 (symplectic: position from the new velocity), then §4.1.2.
    sys.damping_force(v_, fd);
    for (int v : fv) {
      v_.segment<3>(3 * v) += dt * (fd.segment<3>(3 * v) - g.segment<3>(3 * v)) / mass[v];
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
      sys.assemble(x_, 1.0, dt, dt * dt, Linearization::smooth_psd);
      sys.set_contact_band(0);
      hessian_times(1.0, dt, dt * dt, vr, hw);
      rhs = dt * (fr - dt * hw);
    } else {
      Eigen::VectorXd xpr, vpr;
      sys.gather(x_prev, xpr);
      sys.gather(v_prev, vpr);
      sys.set_contact_band(c_.contact_band);
      sys.assemble(x_, 1.0, 2 * dt / 3, 4 * dt * dt / 9, Linearization::smooth_psd);
      sys.set_contact_band(0);
      w = (xr - xpr) / 3 + (2 * dt / 3) * vr;
      hessian_times(1.0, 2 * dt / 3, 4 * dt * dt / 9, w, hw);
      rhs = mr.cwiseProduct(vr - vpr) / 3 + (2 * dt / 3) * (fr - hw);
    }
    // The Jacobian is the smooth positive semi-definite one of
    // Linearization::smooth_psd: the exact one is indefinite under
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
    for (int v : fv) acc.segment<3>(3 * v) = (fd - g).segment<3>(3 * v) / mass[v];
  }
  void step(int n, Eigen::VectorXd& g) override {
    // Average-acceleration Newmark (§4.3.2, β = ¼, γ = ½), solved by Newton:
    //   a'(p') = 4/Δh² (p' − p − Δh v) − a,  v' = v + Δh/2 (a + a')
    //   (solvers::NewmarkRule),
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
    // (Linearization::smooth_psd): Newton takes as many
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
        Eigen::Vector3d a1, v1;
        rule.advance(x_.segment<3>(3 * v) - xp.segment<3>(3 * v), vp.segment<3>(3 * v),
                     ap.segment<3>(3 * v), v1, a1);
        anew.segment<3>(3 * v) = a1;
        v_.segment<3>(3 * v) = v1;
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
      sys.assemble(x_, rule.acceleration_coef(), rule.velocity_coef(), 1.0,
                   Linearization::smooth_psd);
      dv.setZero(r.size());
      if (!solver_.solve(sys.matrix(), -r, dv)) fail("Newmark system not positive definite");
      sys.scatter_add(dv, x_);
    }
    acc = anew;
  }

 private:
  const solvers::NewmarkRule rule{dt};  // β = ¼, γ = ½; damping from the sheet's C
  Eigen::VectorXd acc, xp, vp, ap, dv;
  Eigen::VectorXd x_back1, x_back2;  ///< the positions one and two steps back
  int history = 0;
};

}  // namespace

std::unique_ptr<Stepper> make_stepper(StepperKind kind, StepContext& c) {
  switch (kind) {
    case StepperKind::explicit_euler: return std::make_unique<ExplicitEuler>(c);
    case StepperKind::bdf2: return std::make_unique<Bdf2>(c);
    case StepperKind::newmark: return std::make_unique<Newmark>(c);
  }
  return nullptr;
}

}  // namespace pageturn::solvers
