#pragma once
/// @file spring-bend: Choi & Ko's sheet (survey §4.2): tension-only stretch and
/// shear springs (eq. 10), compression-only bend springs with the buckled-arc
/// quartic f_b (eq. 11), per-spring damping (eq. 12), semi-implicit BDF2
/// (eqs. 13–15) with the force Jacobians.

#include "models/spring_model.hpp"

namespace pageturn {

class SpringBend final : public SpringModel {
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

}  // namespace pageturn
