#pragma once
/// @file spring-basic: Provot's mass-spring sheet (survey §4.1): stretch, shear
/// and bend springs obeying Hooke's law (eq. 4), absolute damping (eq. 5),
/// explicit Euler (eqs. 7–8) with Provot's strain limit τc = 10% (eq. 6).

#include "models/spring_model.hpp"

namespace pageturn {

class SpringBasic final : public SpringModel {
 public:
  explicit SpringBasic(const ModelOptions& options);
  std::string_view name() const override { return "spring-basic"; }

  /// Curvature at which the Hooke bend springs store exactly the stock's
  /// bending energy ½ D κ² (a Hooke spring's energy is quartic in κ, so it can
  /// match only at one curvature): κ_ref = 1/W, a page bent over its own width.
  double reference_curvature() const { return 1.0 / sheet().width; }
};

}  // namespace pageturn
