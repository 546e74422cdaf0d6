#pragma once
/// @file Stateless kernels of spring-dihedral (survey §4.3): the triangle-area
/// stretch energy (eq. 16), and the dihedral-angle bending energy of a hinge
/// (eqs. 18–19), with exact gradients and Hessians. The edge shear energy of
/// eq. 17, K l0 (1 − l/l0)² = ½ (2K/l0)(l − l0)², is a Hooke spring of stiffness
/// 2K/l0 and uses kernels.hpp.
///
/// Gradients and Hessians are closed forms (derivations beside the code). The
/// forward-mode derivative (dual.hpp) of the closed-form gradients, exact to
/// rounding, is kept as the reference the tests compare the Hessians with.
/// @note The survey prints eqs. 16, 17 and 19 with a leading minus sign; an
/// energy that is minimal at rest must be ≥ 0, so we drop it (a sign typo).

#include <Eigen/Core>

namespace pageturn::springs {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

/// Area of triangle (a, b, c): ½ |(b − a) × (c − a)|.
double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Eq. 16: E = K A0 (1 − A/A0)². Gradient ∂E/∂A ∇A with ∂E/∂A = 2K (A/A0 − 1)
/// and ∇_c A = ½ n̂ × (b − a) (cyclic), n̂ the unit normal.
/// Writes any of @p energy, @p grad (a, b, c stacked), @p hess that is non-null.
/// A zero-area triangle has no normal: its gradient and Hessian are set to zero.
void area_energy(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 double rest_area, double k, double* energy, Vec9* grad, Mat9* hess);

/// Signed dihedral angle θ ∈ (−π, π] of the hinge with edge (a, b), triangle
/// T1 = (a, b, c) and T2 = (b, a, d), both counter-clockwise at rest (eq. 18):
/// with N1 = (b − a) × (c − a), N2 = (d − a) × (b − a), ê = (b − a)/|b − a|,
///   θ = atan2((N1 × N2)·ê, N1·N2),
/// 0 when flat, ±π when folded flat over; lifting d above a flat hinge in the
/// z = 0 plane (normals +z) gives θ < 0. Eq. 19 uses (θ − θ0)², so only the
/// magnitude matters for a flat rest state.
double dihedral_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d);

/// ∇θ stacked (a, b, c, d), in the closed form of Bridson et al. (2003):
///   ∇_c θ = −|e| N1/|N1|²,  ∇_d θ = −|e| N2/|N2|²,
///   ∇_a θ = −((c − b)·ê) N1/|N1|² − ((d − b)·ê) N2/|N2|²,
///   ∇_b θ = ((c − a)·ê) N1/|N1|² + ((d − a)·ê) N2/|N2|²,
/// (the four sum to zero: θ is invariant to translation; checked by finite
/// differences in test_spring_kernels).
Vec12 dihedral_angle_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, const Eigen::Vector3d& d);

/// Eq. 19: E = w (θ − θ0)², w = K_bend |l0| / r, r = (t1 + t2)/6.
/// ∇E = 2w (θ − θ0) ∇θ,  ∇²E = 2w (∇θ ∇θᵀ + (θ − θ0) ∇²θ).
/// A hinge with a degenerate triangle contributes nothing.
void hinge_energy(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& d, double rest_angle, double weight, double* energy,
                  Vec12* grad, Mat12* hess);

/// References for the tests: the Hessians of area_energy and hinge_energy as
/// the forward-mode derivative (dual.hpp) of their closed-form gradients.
void area_hessian_forward_mode(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c, double rest_area, double k, Mat9* hess);
void hinge_hessian_forward_mode(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c, const Eigen::Vector3d& d,
                                double rest_angle, double weight, Mat12* hess);

}  // namespace pageturn::springs
