#pragma once
/// @file spring-dihedral: the triangle sheet of survey §4.3: stretch energy of
/// triangle areas (eq. 16), shear energy of edge lengths (eq. 17), bending
/// energy of dihedral angles (eqs. 18–19), damping of eq. 12, Newmark.

#include "models/springs/spring_model.hpp"

namespace pageturn::springs {

class SpringDihedral final : public SpringModelOf<SpringDihedral> {
 public:
  explicit SpringDihedral(const ModelOptions& options);
  std::string_view name() const override { return "spring-dihedral"; }
};

}  // namespace pageturn::springs
