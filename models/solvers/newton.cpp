#include "models/solvers/newton.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "models/solvers/forcing.hpp"

namespace pageturn::solvers {

void LevenbergMarquardt::trial_point(const SheetEnergy& sys, const Eigen::VectorXd& x,
                                     const Eigen::VectorXd& p, double alpha,
                                     const std::vector<char>& contact, Eigen::VectorXd& xt,
                                     std::vector<char>& contact_t) const {
  xt = x;
  sys.scatter_add(p, xt, alpha);
  contact_t = contact;
  if (sys.has_support())
    for (int v : sys.free_vertices())
      if (xt(3 * v + 2) < 0) {
        xt(3 * v + 2) = 0;
        contact_t[v] = 1;
      }
}

bool LevenbergMarquardt::backtrack(const SheetEnergy& sys, Eigen::VectorXd& x,
                                   const NewtonSettings& s, const Eigen::VectorXd& p, double gp,
                                   double php, double& e, Eigen::VectorXd& g,
                                   std::vector<char>& contact) {
  // Newton's step p was refused (the energy rose). Before the next iteration
  // pays for a new solve with a larger μ, try x + αp for α = 1/2, 1/4, …
  // (energy evaluations only) and take the first whose decrease is at least
  // 1e-4 of the quadratic model's, −(α gᵀp + ½ α² pᵀHp) (Armijo's condition on
  // the model; Nocedal & Wright 2006, §3.1). Why: on spring-bend's one-sided
  // springs (a tension-only spring's stiffness jumps from k to 0 at its rest
  // length, where a sheet lying on the stack has most of them) a full step
  // that makes slack springs taut raises the energy where the model predicted
  // a fall; a few energy evaluations find a short enough step along p, where
  // raising μ ×8 per refused iteration takes many new solves to get there
  // (SpringModels.BendNewtonBacktracksThroughItsKinks).
  double alpha = 1;
  for (int k = 0; k < s.backtrack_steps; ++k) {
    alpha *= 0.5;
    trial_point(sys, x, p, alpha, contact, bt_x_, bt_contact_);
    const double ea = sys.energy(bt_x_);
    const double predicted = -(alpha * gp + 0.5 * alpha * alpha * php);
    if (std::isfinite(ea) && e - ea > 0 && e - ea >= 1e-4 * predicted) {
      x.swap(bt_x_);
      e = sys.gradient(x, g);
      contact.swap(bt_contact_);
      return true;
    }
  }
  return false;
}

NewtonEnd LevenbergMarquardt::solve(SheetEnergy& sys, ReusedFactorSolver& solver,
                                    Eigen::VectorXd& x, const NewtonSettings& s, double tol,
                                    int budget, int& iterations, bool inexact) {
  // Levenberg–Marquardt trust region on the total energy with the exact
  // Hessian: solve (H + μM) p = −∇E, take p if the energy falls, and adapt μ by
  // the ratio ρ of actual to predicted decrease. μ = 0 is Newton's step
  // (quadratic convergence at the end); a large μ is a short backward-Euler-like
  // step of size 1/√μ. The exact Hessian, geometric stiffness included, comes
  // first; where H + μM is not positive definite (the bending of a buckled
  // sheet is non-convex, a compressed membrane spring's transverse stiffness
  // −T/l is large), that iteration uses the projected Hessian
  // (Linearization::psd) + μM instead, and μ is raised only if
  // that fails too. The projected one throughout converges several times
  // slower; raising μ on the exact one until it is positive definite takes μM
  // up to the membrane's own stiffness and the steps down to fractions of a
  // millimetre. Not the integrators' smooth_psd: it prices a slack
  // tension-only spring as a stretched one, and with it spring-bend's Newton
  // loses abrupt jumps that it settles with psd
  // (SpringModels.BendNewtonSettlesEveryAbruptJump). A step is also capped at
  // NewtonSettings::max_move of vertex travel.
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
  const double mu0 = s.mu0;
  const double max_move = s.max_move;
  const bool support = sys.has_support();
  const auto& fv = sys.free_vertices();
  const auto& mass = sys.vertex_masses();
  const double gravity = sys.gravity();
  std::vector<char> contact(x.size() / 3, 0);
  if (support)
    for (int v : fv)
      if (x(3 * v + 2) <= 0) {
        x(3 * v + 2) = 0;
        contact[v] = 1;
      }
  double mu = 0;
  iterations = 0;
  double e = sys.gradient(x, g);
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
  // With @p inexact, inexact Newton (solvers::ForcingTerm, as in Newmark's
  // iteration): the linear solve to a relative η_k in [1e-10, 0.05], or until the linear
  // residual is a tenth of the pose's tolerance (in vertex weights) outright.
  // Else to a relative 1e-10. Only the direct attempt of a small move is
  // inexact: further from the answer, on spring-bend's kinked energy
  // (one-sided springs), inexact steps can keep Newton from converging at all.
  solvers::ForcingTerm forcing(1e-10, 0.05);
  double min_weight = std::numeric_limits<double>::infinity();
  for (int v : fv) min_weight = std::min(min_weight, mass[v] * gravity);
  for (int it = 0; it <= budget; ++it) {
    if (!std::isfinite(e) || !g.allFinite()) return NewtonEnd::non_finite;
    // Release contacts the sheet pulls up from the stack.
    for (int v : fv)
      if (contact[v] && g(3 * v + 2) < 0) contact[v] = 0;
    const double r = residual(g);
    if (r <= tol) {
      sys.set_pinned_z({});
      return NewtonEnd::converged;
    }
    if (it == budget) break;
    iterations = it + 1;
    const double eta = forcing.next(r);
    solver.tolerance = inexact ? eta : 1e-10;
    solver.absolute_tolerance = inexact ? 0.1 * tol * min_weight : 0.0;
    sys.gather(g, gr);
    for (std::size_t f = 0; f < fv.size(); ++f)
      if (contact[fv[f]]) gr(3 * f + 2) = 0;
    sys.set_pinned_z(contact);
    bool ok = false;
    // One assembly per iteration; a raised μ only shifts the diagonal.
    sys.assemble(x, mu, 0.0, 1.0, Linearization::exact);
    for (int attempt = 0; attempt < 24 && !ok; ++attempt) {
      p.setZero(gr.size());
      ok = solver.solve(sys.matrix(), -gr, p) && p.dot(gr) < 0;
      if (!ok && attempt == 0) {
        // Indefinite: the projected (PSD) Hessian + μM for this iteration.
        sys.assemble(x, mu, 0.0, 1.0, Linearization::psd);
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
    for (std::size_t f = 0; f < fv.size(); ++f)
      pmp += mass[fv[f]] * p.segment<3>(3 * f).squaredNorm();
    const double predicted = -(gr.dot(p) + 0.5 * (p.dot(hp) - mu * pmp));
    trial_point(sys, x, p, 1.0, contact, xt, contact_t);
    const double et = sys.gradient(xt, gt);
    const double actual = e - et;
    const double noise = 1e-13 * std::abs(e) + 1e-300;
    const double rho = predicted > noise ? actual / predicted : (actual >= -noise ? 1.0 : -1.0);
    const bool accept = std::isfinite(et) && gt.allFinite() &&
                        (actual > 0 || (actual >= -noise && residual(gt) < r));
    if (accept) {
      x = xt;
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
    } else if (std::isfinite(et) &&
               backtrack(sys, x, s, p, gr.dot(p), p.dot(hp) - mu * pmp, e, g, contact)) {
      // A shortened step did lower the energy: the trust region was too
      // large, but not by the 8× a rejection assumes.
      mu = std::max(mu0, 2 * mu);
    } else {
      mu = std::max(mu0, 8 * mu);
    }
  }
  sys.set_pinned_z({});
  return NewtonEnd::not_converged;
}

}  // namespace pageturn::solvers
