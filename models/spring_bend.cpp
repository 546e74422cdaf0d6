#include "models/spring_bend.hpp"

#include <cmath>

#include "models/spring_calibration.hpp"

namespace pageturn {

double stretch_pair_damping(double k, double mass) {
  return PairDamping{}.stretch_ratio * 2.0 * std::sqrt(k * mass);
}

double bend_pair_damping(double omega1, double grammage, double vertex_area, double length,
                         double width) {
  const double k1 = 1.8751040687 / width;
  return 2.0 * omega1 * grammage * vertex_area / (3.0 * length * length * k1 * k1);
}

SpringBend::SpringBend(const ModelOptions& options) : SpringModel(options, Integrator::bdf2) {
  const PaperStock& p = stock();
  const Grid& g = grid();
  const Spacing h = grid_spacing(sheet(), g);
  // Stretch/shear in tension as spring-basic: C11 = E t/(1 − ν²), C12 = ν C11.
  const LatticeSprings mem = membrane_lattice(p, h);
  // Bend springs: the arc law of spring_kernels.hpp stores ½ B θ²/L = ½ B κ_n² L
  // for a spring of length L on an arc of curvature κ_n; matching the plate's
  // ½ k̃ L² κ_n² (k̃ = lattice(D, νD)/4) gives B = k̃ L, and eq. 11's constant is
  // K = B / L² = k̃ / L (newtons). Grid independent: k̃ scales like D, L like h
  // and the count of springs per area like 1/h².
  const LatticeSprings bend = bending_lattice(p, h);
  const double w1 = fundamental_frequency(p, sheet());

  SpringParts parts = lumped_parts(PairDamping{}.air_ratio);
  const double area_v = h.hx * h.hy;
  for (const LatticeBond& b : provot_lattice(sheet(), g)) {
    SpringElement s;
    s.a = b.a;
    s.b = b.b;
    s.rest = b.rest;
    bool is_bend = false;
    switch (b.family) {
      case SpringFamily::stretch_x: s.k = mem.kx; break;
      case SpringFamily::stretch_y: s.k = mem.ky; break;
      case SpringFamily::shear: s.k = mem.kd; break;
      case SpringFamily::bend_x: s.k = bend.kx / 4 / b.rest; is_bend = true; break;
      case SpringFamily::bend_y: s.k = bend.ky / 4 / b.rest; is_bend = true; break;
      case SpringFamily::bend_diag: s.k = bend.kd / 4 / b.rest; is_bend = true; break;
    }
    s.k *= b.share;
    s.law = is_bend ? SpringLaw::arc_bend : SpringLaw::tension_only;
    s.membrane = !is_bend;
    parts.springs.push_back(s);
    const double m = 0.5 * (parts.mass[b.a] + parts.mass[b.b]);
    const double c = is_bend ? b.share * bend_pair_damping(w1, p.grammage, area_v, b.rest,
                                                           sheet().width)
                             : stretch_pair_damping(s.k, m);
    parts.damping_pairs.push_back({b.a, b.b, c});
  }
  if (options.spine == Spine::clamped) {
    // Ghost column at x = −hx, fixed flat, with the bend springs centred on
    // column 0: g(j)–v(1, j) and the diagonals g(j∓1)–v(1, j±1). With the ghost
    // flat and column 1 turned by φ, such a spring's chord is 2L' cos(φ/2), i.e.
    // θ² = 3φ² and it stores ¾ B φ²/L'·… — the mirror condition w₋₁ = w₁ wants
    // the plate's ½ D (2φ/h)² over the half cell, twice the interior spring's
    // B φ²/h: so the ghost springs get K_ghost = (8/3) K (second-order clamp).
    const int base = g.vertex_count();
    for (int j = 0; j < g.ny; ++j) parts.ghosts.emplace_back(-h.hx, h.hy * j, 0.0);
    parts.vertex_count += g.ny;
    parts.mass.resize(parts.vertex_count, 0.0);
    parts.absolute_damping.resize(parts.vertex_count, 0.0);
    parts.ghost_clamp = true;
    const double d_len = std::hypot(h.hx, h.hy);
    auto add = [&](int ghost_row, int i, int j, double rest, double k) {
      SpringElement s;
      s.a = base + ghost_row;
      s.b = j * g.nx + i;
      s.rest = rest;
      s.k = k;
      s.law = SpringLaw::arc_bend;
      parts.springs.push_back(s);
      parts.damping_pairs.push_back(
          {s.a, s.b, bend_pair_damping(w1, p.grammage, area_v, rest, sheet().width)});
    };
    for (int j = 0; j < g.ny; ++j) {
      const double share = (j == 0 || j == g.ny - 1) ? 0.5 : 1.0;
      add(j, 1, j, 2 * h.hx, share * (8.0 / 3.0) * bend.kx / 4 / (2 * h.hx));
      if (j >= 1 && j + 1 < g.ny) {
        const double kd = (8.0 / 3.0) * bend.kd / 4 / (2 * d_len);
        add(j - 1, 1, j + 1, 2 * d_len, kd);
        add(j + 1, 1, j - 1, 2 * d_len, kd);
      }
    }
  }
  init(std::move(parts), 0.020);  // Δh = 20 ms, the survey's (§6.1)
}

}  // namespace pageturn
