#pragma once
/// @file Newmark's rule (survey §4.3, eq. 33; Newmark 1959), once for both
/// physical families: the mass-spring sheet's stepper (steppers.cpp) and the
/// shell's (models/shell/shell_solver.cpp) solve different equations of
/// motion, but advance positions, velocities and accelerations by the same
/// rule.
///
/// With Δx the step's displacement, v and a the rates at the step's start:
///   a' = (Δx − Δh v − Δh² (½ − β) a) / (β Δh²),   v' = v + Δh ((1 − γ) a + γ a').
/// β = ¼, γ = ½ is the trapezoidal (average-acceleration) rule of eq. 33:
/// unconditionally stable and without numerical damping.

#include <Eigen/Core>

namespace pageturn::solvers {

struct NewmarkRule {
  double dt = 0;       ///< Δh, s
  double beta = 0.25;  ///< β
  double gamma = 0.5;  ///< γ
  /// Mass-proportional damping C = c M (survey eq. 36), 1/s; 0 where the sheet
  /// assembles its own damping force.
  double c = 0;

  /// The predictor-corrected offset y = Δx − Δh v − Δh² (½ − β) a, so that
  /// a' = y / (β Δh²); per vertex (or per rotation vector).
  Eigen::Vector3d offset(const Eigen::Vector3d& dx, const Eigen::Vector3d& v,
                         const Eigen::Vector3d& a) const {
    return dx - dt * v - dt * dt * (0.5 - beta) * a;
  }
  /// The part of v' known at the step's start: v + Δh (1 − γ) a.
  Eigen::Vector3d carried(const Eigen::Vector3d& v, const Eigen::Vector3d& a) const {
    return v + dt * (1 - gamma) * a;
  }
  /// ∂(M a' + C v')/∂x per unit mass, (1 + c γ Δh)/(β Δh²): the step matrix's
  /// mass coefficient (the stiffness of ½ k ‖y‖²_M).
  double stiffness() const { return (1 + c * gamma * dt) / (beta * dt * dt); }
  /// ∂a'/∂x = 1/(β Δh²) and ∂v'/∂x = γ/(β Δh), the coefficients of the step
  /// matrix's mass and damping terms.
  double acceleration_coef() const { return 1 / (beta * dt * dt); }
  double velocity_coef() const { return gamma / (beta * dt); }
  /// The rates at the step's end from its displacement @p dx (eq. 33).
  void advance(const Eigen::Vector3d& dx, const Eigen::Vector3d& v, const Eigen::Vector3d& a,
               Eigen::Vector3d& v_new, Eigen::Vector3d& a_new) const {
    a_new = offset(dx, v, a) / (beta * dt * dt);
    v_new = carried(v, a) + gamma * dt * a_new;
  }
};

}  // namespace pageturn::solvers
