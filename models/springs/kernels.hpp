#pragma once
/// @file Stateless kernels of the mass-spring models (survey §4.1, §4.2): the
/// energy, force and stiffness of one two-point spring, and the relative damping
/// of eq. 12. Free functions of positions and rest state, so that they are tested
/// alone against finite differences; the models own the lists of springs and
/// apply them.
///
/// Every spring law is a scalar potential ψ(l) of the length l = |x_b − x_a|.
/// With û = (x_b − x_a)/l:
///   ∇_b ψ = ψ'(l) û = −∇_a ψ,   the force on b is −ψ'(l) û (Hooke: eq. 4),
///   ∂²ψ/∂x_b² = ψ'' ûûᵀ + (ψ'/l)(I − ûûᵀ) =: K,   blocks [K −K; −K K].
/// @note The transverse term ψ'/l is what gives a compressed bend spring its
/// out-of-plane (buckling) stiffness: dropping it makes a flat sheet floppy.

#include <Eigen/Core>

namespace pageturn::springs {

/// ψ and its first two derivatives with respect to the length.
struct SpringScalar {
  double energy = 0;  ///< ψ(l)
  double d1 = 0;      ///< ψ'(l)
  double d2 = 0;      ///< ψ''(l)
};

/// Hooke's law (eq. 4): ψ = ½ k (l − l0)².
SpringScalar hooke(double l, double rest, double k);

/// Tension-only stretch/shear spring of Choi & Ko (eq. 10): Hooke for l ≥ l0,
/// nothing in compression.
SpringScalar tension_only(double l, double rest, double k);

/// The quartic f_b(s) = c4 s⁴ + c3 s³ + c2 s² + c1 s + c0 of eq. 11 (the survey
/// writes it −a4 s⁴ + a3 s³ − a2 s² + a1 s − a0; we keep the signs in the c's).
struct BendQuartic {
  double c0, c1, c2, c3, c4;
  double value(double s) const { return (((c4 * s + c3) * s + c2) * s + c1) * s + c0; }
  double slope(double s) const { return ((4 * c4 * s + 3 * c3) * s + 2 * c2) * s + c1; }
  /// ∫_s^1 f_b(σ) dσ.
  double integral_to_one(double s) const;
};

/// The buckled-arc force law of Choi & Ko, fitted once by least squares.
/// A bend spring of rest length L compressed to the chord d is taken to be bent
/// into a circular arc of length L and angle θ, so d = L sinc(θ/2), and stores
/// the beam's bending energy E = ½ B κ² L = ½ B θ² / L (B = bending stiffness of
/// the strip the spring represents, N·m). The repulsive force is
///   F = −dE/dd = −2 B θ / (L² sinc'(θ/2)) =: (B / L²) f(s),  s = d/L,
/// which runs from f(1) = 12 (onset of buckling; Euler's pinned value is π²) to
/// f(0) = 4π² (the arc closes into a circle). bend_quartic() is the least-squares
/// quartic of f on s ∈ [0, 1] with f_b(1) = 12 held exactly; eq. 11 with K = B/L²
/// then gives the repulsion K f_b(s) along the spring.
/// @note The survey's eq. 4/11 take l = p_kl − p_ij but push p_ij along −l for a
/// stretched spring, i.e. their l points from kl to ij; with that reading its f_b
/// is −ours, and its "positive a_k" are −c_k: a4 ≈ 39.1, a3 ≈ 116.4, a2 ≈ 136.0,
/// a1 ≈ 84.8, a0 ≈ 38.0 — all positive, as the survey says.
const BendQuartic& bend_quartic();

/// The exact arc force law f(s) that bend_quartic() approximates (for tests).
double arc_bend_force(double s);

/// Compression-only bend spring (eq. 11): for l ≤ l0 the force magnitude is
/// K f_b(l/l0), pushing the ends apart, i.e. ψ' = −K f_b(s), ψ'' = −K f_b'(s)/l0,
/// ψ = K l0 ∫_s^1 f_b; nothing in extension.
/// @note The force jumps from 0 to K f_b(1) ≈ 12 K at l = l0 (Choi & Ko's
/// immediate buckling). The energy is continuous, and because a transverse
/// deflection w shortens the chord by O(w²), it is smooth in w at the flat state.
/// That jump makes the flat state a kink of the energy, on which Newton's line
/// search stalls; so the onset is spread over a relative compression δ =
/// kBendOnset (a smoothstep from 0 to f_b(1)), which leaves the law exact for
/// θ² > 24δ, i.e. arcs bent by more than 0.015 rad per spring.
inline constexpr double kBendOnset = 1e-5;
SpringScalar arc_bend(double l, double rest, double k, const BendQuartic& fb);

/// Hooke bend spring of Provot (spring-basic): Hooke in both directions.
/// (Same as hooke(); named for the model's springs.)
inline SpringScalar provot_bend(double l, double rest, double k) { return hooke(l, rest, k); }

/// Gradient and stiffness of a spring with scalar law @p s between @p xa and
/// @p xb: writes ∇_b ψ (∇_a ψ is its negative) and the block K above.
/// Degenerate l → 0 uses l = 1e-12·rest along the z axis, so the result stays finite.
void spring_derivatives(const Eigen::Vector3d& xa, const Eigen::Vector3d& xb, double rest,
                        const SpringScalar& s, Eigen::Vector3d* grad_b, Eigen::Matrix3d* block);

/// Relative damping of eq. 12 for one spring: the force on a is −c (v_a − v_b),
/// on b its negative; its velocity Jacobian is −c [I −I; −I I].
inline Eigen::Vector3d relative_damping_force(const Eigen::Vector3d& va, const Eigen::Vector3d& vb,
                                              double c) {
  return -c * (va - vb);
}

}  // namespace pageturn::springs
