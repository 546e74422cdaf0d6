#include "models/springs/dihedral.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include "models/core/mesh.hpp"
#include "models/springs/bend.hpp"
#include "models/springs/calibration.hpp"
#include "models/springs/dihedral_kernels.hpp"

namespace pageturn::springs {

SpringDihedral::SpringDihedral(const ModelOptions& options)
    : SpringModelOf(options, Integrator::newmark) {
  const PaperStock& p = stock();
  const Grid& g = grid();
  const Spacing h = grid_spacing(sheet(), g);
  const double nu = p.poisson_ratio;
  const double c11 = p.membrane_stiffness() / (1 - nu * nu);
  // Membrane. Edge springs (eq. 17: K l0 (1 − l/l0)² = ½ (2K/l0)(l − l0)²) give a
  // lattice with C12 = C66 (calibration.hpp); the area term (eq. 16:
  // K A0 (1 − A/A0)² ≈ K A0 (tr ε)²) adds 2K to C11 and C12 alike. The isotropic
  // plate C11, C12 = ν C11, C66 = (1 − ν) C11 / 2 is then matched exactly by
  //   springs: C11_s = 3(1 − ν) C11 / 2, C12_s = C66 = (1 − ν) C11 / 2,
  //   area:    K_stretch = (3ν − 1) C11 / 4,
  // which is ≈ 0 (−0.25% of C11) for office80's ν = 0.33: at ν = 1/3 springs alone
  // are exact. Both diagonals of every cell carry a spring (see below).
  const LatticeSprings mem =
      lattice_springs(1.5 * (1 - nu) * c11, 0.5 * (1 - nu) * c11, h.hx, h.hy);
  // Negative for ν < 1/3 (office80: −0.25% of C11): an area energy with K < 0
  // is unbounded below under large expansion, so it is clamped at 0 and the
  // lattice alone carries the membrane (C12 then 1.5% low).
  const double k_stretch = std::max(0.0, (3 * nu - 1) * c11 / 4);
  // Bending (eq. 19): E = K_bend (l0 / r) θ², r = (t1 + t2)/6. Bend the sheet to
  // a cylinder of curvature κ about the y axis: each cell stays planar, the
  // diagonal and x-edge hinges stay flat, and a y-edge hinge (l0 = hy, heights
  // t1 = t2 = hx, so r = hx/3) turns by the change of slope θ = κ hx. One such
  // hinge per cell stores K_bend hy (3/hx) κ² hx² = 3 K_bend κ² (hx hy), i.e. an
  // energy density 3 K_bend κ², which is the plate's ½ D κ² for
  //   K_bend = D / 6,
  // on any grid and for both axes (the x-edges under a bend about x alike).
  const double k_bend = p.bending_stiffness() / 6.0;
  const double w1 = fundamental_frequency(p, sheet());

  SpringParts parts = lumped_parts(PairDamping{}.air_ratio);
  const auto rest = rest_positions(sheet(), g);
  auto pos = [&](int v) { return Eigen::Vector3d(rest[v].x, rest[v].y, rest[v].z); };
  // Fig. 10's right-angled triangles, in both triangulations of the grid (the
  // diagonal v00–v11 of the viewer's mesh, and v10–v01), each carrying half of
  // the bending and area energy. Why both: with one diagonal, a y-edge hinge
  // sees the vertices (i−1, j) and (i+1, j+1) across it, so it measures the
  // curvature along a skewed direction and couples bending to twist: on the
  // heavy-elastica cantilever (κ = 1, 2.4) the sag error then grows with
  // refinement (8, 16, 32 columns: 0.7, 2.2, 5.4% of W at κ = 1) and the tip
  // tilts across the width by 7–12% of W. The mirrored triangulation has the
  // mirrored skew, so the union is symmetric and the coupling cancels; for a
  // cylinder either one alone already stores 3 K_bend κ² per cell (above), so
  // half of each gives the same K_bend = D/6. (Alternating the diagonal cell by
  // cell instead is softer by 15–50%: it lets cells fold along their
  // diagonals.) The membrane springs are then the lattice of
  // calibration.hpp exactly, with both diagonals.
  struct Side1 {
    int a, b, opposite, tri;
  };
  const double area_v = h.hx * h.hy;
  std::map<std::pair<int, int>, char> membrane_edges;  // edge → number of cells it bounds (1, 2)
  for (int mesh = 0; mesh < 2; ++mesh) {
    std::vector<std::array<int, 3>> tris;
    for (int j = 0; j + 1 < g.ny; ++j)
      for (int i = 0; i + 1 < g.nx; ++i) {
        const int v00 = j * g.nx + i, v10 = v00 + 1, v01 = v00 + g.nx, v11 = v01 + 1;
        if (mesh == 0) {
          tris.push_back({v00, v10, v11});
          tris.push_back({v00, v11, v01});
        } else {
          tris.push_back({v00, v10, v01});
          tris.push_back({v10, v11, v01});
        }
      }
    std::map<std::pair<int, int>, std::vector<Side1>> edges;
    for (int t = 0; t < static_cast<int>(tris.size()); ++t) {
      const auto& tr = tris[t];
      for (int e = 0; e < 3; ++e) {
        const int a = tr[e], b = tr[(e + 1) % 3], c = tr[(e + 2) % 3];
        edges[{std::min(a, b), std::max(a, b)}].push_back({a, b, c, t});
      }
      if (k_stretch > 0)
        parts.areas.push_back(AreaElement{tr[0], tr[1], tr[2],
                                          triangle_area(pos(tr[0]), pos(tr[1]), pos(tr[2])),
                                          0.5 * k_stretch});
    }
    for (const auto& [key, sides] : edges) {
      auto& cells = membrane_edges[key];
      cells = std::max<char>(cells, static_cast<char>(sides.size()));
      if (sides.size() != 2) continue;
      const Side1& s1 = sides[0];
      const Side1& s2 = sides[1];
      const double l0 = (pos(key.second) - pos(key.first)).norm();
      const double t1 = 2 * triangle_area(pos(s1.a), pos(s1.b), pos(s1.opposite)) / l0;
      const double t2 = 2 * triangle_area(pos(s2.a), pos(s2.b), pos(s2.opposite)) / l0;
      const double r = (t1 + t2) / 6.0;
      parts.hinges.push_back({s1.a, s1.b, s1.opposite, s2.opposite, 0.0, 0.5 * k_bend * l0 / r});
      const double span = (pos(s1.opposite) - pos(s2.opposite)).norm();
      parts.damping_pairs.push_back(
          {s1.opposite, s2.opposite,
           0.5 * bend_pair_damping(w1, p.grammage, area_v, span, sheet().width)});
    }
    if (options.spine == Spine::clamped) {
      // Ghost column at x = −hx, fixed flat: each column-0 edge gets a hinge to
      // the ghost triangle mirroring its one triangle's opposite vertex. Its
      // angle is the slope w₁/hx of the first cell, half the angle 2w₁/hx the
      // mirror image w₋₁ = w₁ would give, and it stands for the half cell
      // [0, hx/2]: weight 2 × the interior hinge's (½ · 2² / 1 = 2), so the
      // clamp is the second-order condition w'(0) = 0. Halved per mesh.
      if (mesh == 0) {
        for (int j = 0; j < g.ny; ++j) parts.ghosts.emplace_back(-h.hx, rest[j * g.nx].y, 0.0);
      }
      const int base = g.vertex_count();
      for (int j = 0; j + 1 < g.ny; ++j) {
        const auto& side = edges.at({j * g.nx, (j + 1) * g.nx}).front();
        const int ghost = base + side.opposite / g.nx;
        const double r = (h.hx + h.hx) / 6.0;
        parts.hinges.push_back(
            {side.a, side.b, side.opposite, ghost, 0.0, 0.5 * 2.0 * k_bend * h.hy / r});
      }
    }
  }
  if (options.spine == Spine::clamped) {
    parts.vertex_count += g.ny;
    parts.mass.resize(parts.vertex_count, 0.0);
    parts.absolute_damping.resize(parts.vertex_count, 0.0);
    parts.ghost_clamp = true;
  }
  for (const auto& [key, cells] : membrane_edges) {
    const auto [a, b] = key;
    const Eigen::Vector3d d = pos(b) - pos(a);
    const double l0 = d.norm();
    const bool along_x = std::abs(d.y()) < 1e-12 * l0;
    const bool along_y = std::abs(d.x()) < 1e-12 * l0;
    double k = along_x ? mem.kx : along_y ? mem.ky : mem.kd;
    if (cells == 1 && (along_x || along_y)) k *= 0.5;  // boundary edge: one cell's share
    SpringElement sp;
    sp.a = a;
    sp.b = b;
    sp.rest = l0;
    sp.k = k;
    sp.law = SpringLaw::hooke;
    sp.membrane = true;
    parts.springs.push_back(sp);
    parts.damping_pairs.push_back(
        {a, b, stretch_pair_damping(k, 0.5 * (parts.mass[a] + parts.mass[b]))});
  }
  // Δh = 5 ms: the survey used 20 ms (§6.1), at which average-acceleration
  // Newmark diverged on office80 paper in the stability sweep (README table).
  init(std::move(parts), 0.005);
}

}  // namespace pageturn::springs
