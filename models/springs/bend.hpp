#pragma once
/// @file spring-bend: Choi & Ko's sheet (survey §4.2): tension-only stretch and
/// shear springs (eq. 10), compression-only bend springs with the buckled-arc
/// quartic f_b (eq. 11), per-spring damping (eq. 12), semi-implicit BDF2
/// (eqs. 13–15) with the force Jacobians.

#include "models/springs/spring_model.hpp"

namespace pageturn::springs {

/// Why the fast solver's sheet differs from eqs. 10–11 (and where it does not).
/// Newton/LM on eqs. 10–11 as written does not converge, and BDF2 takes
/// minutes to come to rest. The energy is conservative and its Hessian exact
/// (test_spring_kernels), but
/// - a bend spring's energy is linear in its chord's shortening, K L f_b(1)(1 − s)
///   (that is what makes it quadratic in a transverse deflection, since 1 − s
///   is quadratic in it): a kink at s = 1 of slope 12 K, where every bend spring
///   of the flat sheet sits and every one across a fold's straight direction
///   stays; smoothed over 1 − s < 10⁻⁵ (kBendOnset), its energy there is
///   ∝ θ⁶, so the sheet has no bending stiffness below ~0.015 rad per spring:
///   flat modes (the cantilever's tip, every curvature across it) on a kink;
/// - the bending of Choi & Ko's sheet is a self-stress: a compressed bend spring
///   pushes its ends apart with 12 K and the stretch springs along its line
///   hold them with that tension (its transverse stiffness T/h against the
///   bend spring's −12 K/2h is the bending stiffness). At the flat state the
///   self-stress is switched off (no spring is compressed), and in compression
///   the tension-only springs (eq. 10) have no stiffness at all. In Newton's
///   softened-membrane stages a bend spring's push then stretches the sheet
///   (a uniform push with nothing to balance it at rest: 37% strain at ×1e-4).
/// So with --solver fast the self-stress is built in at rest: each bend spring
/// is pre-compressed to s = 1 − σ (rest length L/(1 − σ), K scaled so that it
/// pushes exactly 12 K at rest), and its push is carried by prestress springs
/// (Hooke, rest length l/2, stiffness 2T/l: tension T at the rest length l)
/// along the two segments it spans, so the flat sheet is in equilibrium at rest
/// at any membrane stiffness, including the solver's softened-membrane stages
/// (which do not scale the prestress). The bending energy is then smooth at the
/// flat state (the tension-only springs are C¹ there, as they were) and every
/// bending mode has its stiffness. A bend spring shorter
/// than L pushes with K' f_b((1 − σ) s), K' = 12 K / f_b(1 − σ): within 1% of
/// eq. 11's K f_b(s) (the quartic's own fit of the arc law is within 4%);
/// between L and L/(1 − σ) it keeps pushing where eq. 11 stops (that removes
/// the kink), and the kink itself sits at an extension of 2%, which the nearly
/// inextensible sheet does not reach. The survey's sheet and this one differ
/// where a bend spring is nearly straight; the calibration of K is the same.
/// The stretch/shear springs stay tension-only (eq. 10): Hooke
/// both ways converges the cantilever as well, but on the first
/// pose of a drag from the flat sheet (16×24, pointer 1 cm up the edge) Newton
/// stays in the flat, in-plane-compressed saddle with a spring stretched 50%,
/// where the tension-only sheet goes slack and converges (31/31 poses).
/// --solver survey is eqs. 9–15 as the survey states them: no pre-compression,
/// no prestress springs, BDF2.
inline constexpr double kBendPrecompression = 0.02;

class SpringBend final : public SpringModelOf<SpringBend> {
 public:
  explicit SpringBend(const ModelOptions& options);
  std::string_view name() const override { return "spring-bend"; }
};

/// Damping constants shared by spring-bend and spring-dihedral (eq. 12).
/// Stretch-type pairs: c = ζ_s · 2√(k m), ζ_s = ½, a half-critically damped
/// spring, so in-plane ringing dies within a few periods even under Newmark
/// (which has no numerical damping). Bend-type pairs: a mode w ∝ sin(k₁x) gives
/// the pair a relative speed ≈ L k₁ ẇ, so a pair damping c_b removes energy at
/// the rate γ = c_b L² k₁² / (ρ_A A_v) (A_v = hx·hy per vertex); with three bend
/// families sharing γ = 2 ω1 (critical for the slowest mode, k₁ = 1.875/W):
/// c_b = 2 ω1 ρ_A A_v / (3 L² k₁²). Plus air drag 2·0.1·ω1·m per vertex (not
/// in the survey: eq. 12 cannot damp a rigid swing of the page about a hinged
/// spine).
struct PairDamping {
  double stretch_ratio = 0.5;
  double air_ratio = 0.1;
};
double stretch_pair_damping(double k, double mass);
double bend_pair_damping(double omega1, double grammage, double vertex_area, double length,
                         double width);

}  // namespace pageturn::springs
