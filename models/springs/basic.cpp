#include "models/springs/basic.hpp"

#include <cmath>

#include "models/springs/calibration.hpp"

namespace pageturn::springs {

SpringBasic::SpringBasic(const ModelOptions& options)
    : SpringModelOf(options, Integrator::explicit_euler) {
  const PaperStock& p = stock();
  const Grid& g = grid();
  const Spacing h = grid_spacing(sheet(), g);
  // Stretch and shear (calibration.hpp): C11 = E t/(1 − ν²), C12 = ν C11,
  // so a strip pulled along x or y has stiffness E·t per unit width.
  const LatticeSprings mem = membrane_lattice(p, h);
  // Bend springs: the plate's D11 = D, D12 = νD on bonds of double length,
  // k̃ = lattice/4, stores ½ k̃ L² κ_n². A bend spring's middle vertex is a
  // vertex of the sheet, so on a bend of curvature κ the spring spans the
  // two-segment polyline turned by φ = κ h = κ L/2 at its middle, and its chord
  // is shortened by δ = L (1 − cos(φ/2)) ≈ L φ²/8 = L³κ²/32 (not the arc's
  // L³κ²/24, with which the springs would store 9/16 of the intended energy). It
  // stores ½ k_b δ² = ½ k_b L⁶ κ⁴ / 1024; equal to the plate at κ = κ_ref when
  //   k_b = 1024 k̃ / (L⁴ κ_ref²).
  // (At κ < κ_ref the spring is softer than the plate, at κ > κ_ref stiffer:
  // Provot's sheet has no bending stiffness at the flat state, §4.2's point.)
  const LatticeSprings bend = bending_lattice(p, h);
  const double kref = reference_curvature();
  auto provot_k = [kref](double ktilde, double len) {
    return 1024.0 * ktilde / (std::pow(len, 4) * kref * kref);
  };

  // Eq. 5: D = −K_d ṗ with K_d = 2 ω1 m_ij, critical damping of the page's
  // slowest (cantilever) mode, so the explicit integration settles in a few 1/ω1.
  SpringParts parts = lumped_parts(1.0);
  for (const LatticeBond& b : provot_lattice(sheet(), g)) {
    SpringElement s;
    s.a = b.a;
    s.b = b.b;
    s.rest = b.rest;
    s.law = SpringLaw::hooke;
    switch (b.family) {
      case SpringFamily::stretch_x:
        s.k = mem.kx;
        s.limited = s.membrane = true;
        break;
      case SpringFamily::stretch_y:
        s.k = mem.ky;
        s.limited = s.membrane = true;
        break;
      case SpringFamily::shear:
        s.k = mem.kd;
        s.limited = s.membrane = true;
        break;
      case SpringFamily::bend_x: s.k = provot_k(bend.kx / 4, b.rest); break;
      case SpringFamily::bend_y: s.k = provot_k(bend.ky / 4, b.rest); break;
      case SpringFamily::bend_diag: s.k = provot_k(bend.kd / 4, b.rest); break;
    }
    s.k *= b.share;
    parts.springs.push_back(s);
  }
  parts.strain_limit = 0.1;  // τc, §4.1.2
  init(std::move(parts), 0.0);
}

}  // namespace pageturn::springs
