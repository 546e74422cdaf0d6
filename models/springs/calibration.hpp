#pragma once
/// @file Calibration of the mass-spring constants from the paper stock, shared
/// by spring-basic, spring-bend and spring-dihedral. Every constant of those
/// models comes from E, ν, t and the grammage through these functions, so that
/// the three describe the same sheet at any grid size.
///
/// Spring lattice (the derivation every stiffness below uses). A bond of rest
/// vector r0 = L r̂ and stiffness k under a small uniform strain ε stores
/// ½ k L² (r̂·ε·r̂)². Summing the bonds of one rectangular cell hx × hy — one
/// x-bond (L = hx), one y-bond (L = hy), two diagonals (L = √(hx² + hy²),
/// r̂ = (hx, ±hy)/L) — and dividing by the cell's area gives the energy density
///   W = ½ [C11 ε_xx² + C22 ε_yy² + 2 C12 ε_xx ε_yy + 4 C66 ε_xy²] with
///   C11 = (k_x hx² + 2 k_d hx⁴/L²)/(hx hy),  C22 likewise,
///   C12 = C66 = 2 k_d hx² hy² / (L² hx hy)    (Cauchy's relation: ν = 1/3).
/// Solving for given C11 = C22 and C12:
///   k_d = C12 L² / (2 hx hy),  k_x = C11 hy/hx − C12 hx/hy,  k_y = C11 hx/hy − C12 hy/hx,
/// independent of the grid's size for a fixed aspect ratio (square cells:
/// k_x = C11 − C12, k_d = C12). Membrane: C11 = E t/(1 − ν²), C12 = ν C11, so
/// uniaxial stiffness is E·t exactly; the lattice's shear modulus νC11 differs
/// from the isotropic E t/2(1 + ν) by (3ν − 1)/(1 − ν)·½ … 1.5% for ν = 0.33.
/// Bonds on the sheet's boundary belong to one cell instead of two: halved.
/// Cells more elongated than hy/hx ∉ [√(C12/C11), √(C11/C12)] would need a
/// negative axial spring; there C12 is reduced to ½ C11 min(hx/hy, hy/hx)².
///
/// Bending uses the same algebra with curvatures for strains: a bend spring of
/// length L along r̂ sees the normal curvature κ_n = r̂·κ·r̂ and should store
/// ½ k̃ L² κ_n² with k̃ from the formulas above for C11 = D, C12 = νD. Bend
/// springs span two cells and there is one per vertex and direction, so
/// k̃ = (the lattice k for C = D)/4 (L doubles, the count per area stays).

#include <vector>

#include "models/core/sheet.hpp"

namespace pageturn::springs {

struct LatticeSprings {
  double kx = 0, ky = 0, kd = 0;
};

/// The lattice stiffnesses (per bond) for moduli C11 = C22 = @p c11, C12 = @p c12
/// on cells @p hx × @p hy (see the file comment). Units follow C (N/m for a
/// membrane, N·m for bending).
LatticeSprings lattice_springs(double c11, double c12, double hx, double hy);

/// The stock with E multiplied by @p stiffness_scale (stability sweeps).
PaperStock scaled_stock(const PaperStock& stock, double stiffness_scale);

/// Grid spacing of a sheet on a grid.
struct Spacing {
  double hx = 0, hy = 0;
};
Spacing grid_spacing(const Sheet& sheet, const Grid& grid);

/// The membrane lattice of the stock: C11 = E t/(1 − ν²), C12 = ν C11, so that a
/// strip pulled along x or y has stiffness E·t per unit width.
LatticeSprings membrane_lattice(const PaperStock& stock, const Spacing& h);
/// The bending lattice of the stock: the plate's D11 = D, D12 = νD.
LatticeSprings bending_lattice(const PaperStock& stock, const Spacing& h);

/// Lumped mass of vertex (i, j): grammage × its share of the sheet (a quarter of
/// each adjacent cell), so the masses sum to grammage·W·H.
double vertex_mass(const PaperStock& stock, const Sheet& sheet, const Grid& grid, int i, int j);

/// Angular frequency of the page's slowest bending mode, the cantilever of
/// length W clamped at the spine: ω1 = 1.8751² √(D / ρ_A) / W² (Euler–Bernoulli).
/// The damping constants are set from it so the page settles in a few 1/ω1.
double fundamental_frequency(const PaperStock& stock, const Sheet& sheet);

/// The spring families of Provot's lattice (§4.1, Fig. 6).
enum class SpringFamily : unsigned char { stretch_x, stretch_y, shear, bend_x, bend_y, bend_diag };

/// One spring of the lattice: vertices, rest length, family and its share of
/// the family's stiffness (½ for bonds along the sheet's boundary, see above).
struct LatticeBond {
  int a = 0, b = 0;
  double rest = 0;
  SpringFamily family = SpringFamily::stretch_x;
  double share = 1;
};

/// Provot's springs on the grid: stretch (i±1, j), (i, j±1); shear (i±1, j±1);
/// bend (i±2, j), (i, j±2), (i±2, j±2). Each pair once.
std::vector<LatticeBond> provot_lattice(const Sheet& sheet, const Grid& grid);

}  // namespace pageturn::springs
