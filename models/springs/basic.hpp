#pragma once
/// @file spring-basic: Provot's mass-spring sheet (survey §4.1): stretch, shear
/// and bend springs obeying Hooke's law (eq. 4), absolute damping (eq. 5),
/// explicit Euler (eqs. 7–8) with Provot's strain limit τc = 10% (eq. 6).

#include "models/springs/spring_model.hpp"

namespace pageturn::springs {

/// Why the fast solver (Newton/LM) does not get Provot's sheet from flat to a
/// cantilever at 16×24 (measured: κ ≈ 1 … 50, "did not converge"; explicit
/// Euler does, in 0.3–0.6 million steps): at the flat state every spring is at
/// its rest length, so every transverse stiffness ψ'/l is zero and the bending
/// energy is quartic in the deflection, ½ k_b δ² with δ ∝ w²: the Hessian is
/// singular in every out-of-plane direction. Then (a) the load continuation
/// cannot take a small first step, since the sag grows like q^(1/3) (1/64 of
/// the weight already gives 1/4 of the sag), and (b) every LM step from there
/// is a vertical move that stretches the stiff membrane to second order, which
/// the quadratic model does not predict: steps are rejected and accepted in
/// turn with μ swinging by 10× (traced: 40 iterations per substep never
/// suffice, nor the 400 of the long run). The model is the survey's (§4.1, the
/// point of §4.2); a fix is the solver's: e.g. trial steps that keep the
/// membrane's lengths (a projection was tried: not enough alone), or a start
/// from a bent sheet instead of the flat one.
class SpringBasic final : public SpringModelOf<SpringBasic> {
 public:
  explicit SpringBasic(const ModelOptions& options);
  std::string_view name() const override { return "spring-basic"; }

  /// Curvature at which the Hooke bend springs store exactly the stock's
  /// bending energy ½ D κ² (a Hooke spring's energy is quartic in κ, so it can
  /// match only at one curvature): κ_ref = 1/W, a page bent over its own width.
  double reference_curvature() const { return 1.0 / sheet().width; }
};

}  // namespace pageturn::springs
