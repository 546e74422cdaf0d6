#include "models/springs/bend.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "models/core/mesh.hpp"

#include "models/springs/calibration.hpp"
#include "models/springs/kernels.hpp"

namespace pageturn::springs {

double stretch_pair_damping(double k, double mass) {
  return PairDamping{}.stretch_ratio * 2.0 * std::sqrt(k * mass);
}

double bend_pair_damping(double omega1, double grammage, double vertex_area, double length,
                         double width) {
  const double k1 = 1.8751040687 / width;
  return 2.0 * omega1 * grammage * vertex_area / (3.0 * length * length * k1 * k1);
}

SpringBend::SpringBend(const ModelOptions& options) : SpringModelOf(options, Integrator::bdf2) {
  const PaperStock& p = stock();
  const Grid& g = grid();
  const Spacing h = grid_spacing(sheet(), g);
  const bool fast = options.solver != "survey";
  // Stretch/shear in tension as spring-basic: C11 = E t/(1 − ν²), C12 = ν C11.
  const LatticeSprings mem = membrane_lattice(p, h);
  // Bend springs: the arc law of kernels.hpp stores ½ B θ²/L for a
  // spring of length L bent into an arc of angle θ, i.e. K L · 12 (1 − s) with
  // 1 − s = θ²/24 for gentle bends. But a bend spring's middle vertex is a
  // vertex of the sheet: the spring spans the two-segment polyline a–b–c, and
  // a turn φ at b (curvature κ_n = φ/h, arc angle θ = 2φ) shortens its chord to
  // L cos(φ/2), 1 − s = φ²/8, not the arc's θ²/24 = φ²/6. So the spring stores
  // 3/4 of what Choi & Ko's arc assumes: 12 K L φ²/8 = 3 K h φ² (L = 2h).
  // Matching the plate's ½ k̃ L² κ_n² = 2 k̃ φ² (k̃ = lattice(D, νD)/4) gives
  //   K = 2 k̃ / (3 h) = (4/3) k̃ / L   (newtons).
  // Grid independent: k̃ scales like D, L like h and the count of springs per
  // area like 1/h². (Without the 4/3 the cantilever sags 28% too far at
  // κ ≈ 1, 3.5% of W.)
  const LatticeSprings bend = bending_lattice(p, h);
  const double w1 = fundamental_frequency(p, sheet());
  const BendQuartic& fb = bend_quartic();
  // The fast solver's sheet (bend.hpp says why): bend springs
  // pre-compressed to s = 1 − σ at rest, their push at rest carried by
  // prestress springs along the two segments each one spans.
  const double sigma = kBendPrecompression;
  std::map<std::pair<int, int>, double> prestress;  // vertex pair → tension at rest, N
  auto carry = [&](int a, int b, double c) { prestress[{std::min(a, b), std::max(a, b)}] += c; };
  // One bend spring of constant K between a and c through b (−1: none).
  auto bend_spring = [&](int a, int b, int c, double rest, double k) {
    SpringElement s;
    s.a = a;
    s.b = c;
    s.law = SpringLaw::arc_bend;
    if (fast) {
      s.rest = rest / (1.0 - sigma);
      s.k = k * fb.value(1.0) / fb.value(1.0 - sigma);  // push at rest: exactly 12 K
      const double push = s.k * fb.value(1.0 - sigma);
      carry(a, b, push);
      carry(b, c, push);
    } else {
      s.rest = rest;
      s.k = k;
    }
    return s;
  };

  SpringParts parts = lumped_parts(PairDamping{}.air_ratio);
  const double area_v = h.hx * h.hy;
  for (const LatticeBond& b : provot_lattice(sheet(), g)) {
    SpringElement s;
    bool is_bend = true;
    double k = 0;
    switch (b.family) {
      case SpringFamily::stretch_x:
        k = mem.kx;
        is_bend = false;
        break;
      case SpringFamily::stretch_y:
        k = mem.ky;
        is_bend = false;
        break;
      case SpringFamily::shear:
        k = mem.kd;
        is_bend = false;
        break;
      case SpringFamily::bend_x: k = bend.kx / 4; break;
      case SpringFamily::bend_y: k = bend.ky / 4; break;
      case SpringFamily::bend_diag: k = bend.kd / 4; break;
    }
    if (is_bend) {
      // (4/3) k̃ / L, above; the middle vertex is halfway in index space.
      s = bend_spring(b.a, (b.a + b.b) / 2, b.b, b.rest, b.share * (4.0 / 3.0) * k / b.rest);
    } else {
      s.a = b.a;
      s.b = b.b;
      s.rest = b.rest;
      s.k = b.share * k;
      s.membrane = true;
      s.law = SpringLaw::tension_only;  // eq. 10, for both solvers (bend.hpp)
    }
    parts.springs.push_back(s);
    const double m = 0.5 * (parts.mass[b.a] + parts.mass[b.b]);
    const double c =
        is_bend ? b.share * bend_pair_damping(w1, p.grammage, area_v, b.rest, sheet().width)
                : stretch_pair_damping(s.k, m);
    parts.damping_pairs.push_back({b.a, b.b, c});
  }
  if (options.spine == Spine::clamped) {
    // Ghost column at x = −hx, fixed flat, with the bend springs centred on
    // column 0: g(j)–v(1, j) and the diagonals g(j∓1)–v(1, j±1). With the ghost
    // flat and column 1 turned by φ, such a spring spans the polyline
    // g–v(0)–v(1) turned by φ at v(0) and stores 3 K_ghost h φ² (above); the
    // mirror condition w₋₁ = w₁ wants half (the sheet's half cell) of what an
    // interior spring turned by 2φ stores, ½ · 2 k̃ (2φ)² = 4 k̃ φ²: so
    // K_ghost = 4 k̃ / (3h) = (8/3) k̃ / L, twice the interior K (second-order
    // clamp).
    const int base = g.vertex_count();
    for (int j = 0; j < g.ny; ++j) parts.ghosts.emplace_back(-h.hx, h.hy * j, 0.0);
    parts.vertex_count += g.ny;
    parts.mass.resize(parts.vertex_count, 0.0);
    parts.absolute_damping.resize(parts.vertex_count, 0.0);
    parts.ghost_clamp = true;
    const double d_len = std::hypot(h.hx, h.hy);
    auto add = [&](int ghost_row, int mid_row, int i, int j, double rest, double k) {
      parts.springs.push_back(bend_spring(base + ghost_row, mid_row * g.nx, j * g.nx + i, rest, k));
      parts.damping_pairs.push_back(
          {base + ghost_row, j * g.nx + i,
           bend_pair_damping(w1, p.grammage, area_v, rest, sheet().width)});
    };
    for (int j = 0; j < g.ny; ++j) {
      const double share = (j == 0 || j == g.ny - 1) ? 0.5 : 1.0;
      add(j, j, 1, j, 2 * h.hx, share * (8.0 / 3.0) * bend.kx / 4 / (2 * h.hx));
      if (j >= 1 && j + 1 < g.ny) {
        const double kd = (8.0 / 3.0) * bend.kd / 4 / (2 * d_len);
        add(j - 1, j, 1, j + 1, 2 * d_len, kd);
        add(j + 1, j, 1, j - 1, 2 * d_len, kd);
      }
    }
  }
  if (fast) {
    // The prestress springs: a Hooke spring of rest length l/2 and stiffness
    // 2T/l pulls with exactly T at the rest length l, so each line of the flat
    // sheet is in equilibrium at rest with every bend spring pushing 12 K; its
    // axial stiffness 2T/l is ~1e-4 of the membrane's (it stands in for the
    // stretch springs' own tension, which is not scaled by the solver's
    // softened-membrane stages). Pairs between two fixed vertices (the ghost
    // and the spine column) are left out.
    const auto rest = rest_positions(sheet(), g);
    auto pos = [&](int v) {
      if (v < g.vertex_count()) return Eigen::Vector3d(rest[v].x, rest[v].y, rest[v].z);
      return Eigen::Vector3d(parts.ghosts[v - g.vertex_count()]);
    };
    for (const auto& [pair, tension] : prestress) {
      const auto [a, b] = pair;
      if (a >= g.vertex_count() || b >= g.vertex_count()) continue;
      SpringElement s;
      s.a = a;
      s.b = b;
      const double l = (pos(b) - pos(a)).norm();
      s.rest = 0.5 * l;
      s.k = 2.0 * tension / l;
      s.law = SpringLaw::hooke;
      parts.springs.push_back(s);
    }
  }
  // Δh = 10 ms: the survey used 20 ms (§6.1), at which BDF2 reported strain
  // past its bound on abrupt pointer jumps at 16×24 (stability sweep,
  // tools/spring_stability_sweep: 4 of 8 jumps at E ×1 and ×10, none
  // at 10 ms or 1 ms; one linearized step turns a flap too far).
  init(std::move(parts), 0.010);
}

}  // namespace pageturn::springs
