#include "models/springs/calibration.hpp"

#include <algorithm>
#include <cmath>

namespace pageturn::springs {

LatticeSprings lattice_springs(double c11, double c12, double hx, double hy) {
  // k_x ≥ 0 needs C12 ≤ C11 (hy/hx)², k_y ≥ 0 needs C12 ≤ C11 (hx/hy)²: on
  // elongated cells the Poisson coupling is reduced to half that bound so that
  // no spring is negative (the uniaxial stiffness C11 stays exact).
  const double r = std::min(hx / hy, hy / hx);
  c12 = std::min(c12, 0.5 * c11 * r * r);
  const double l2 = hx * hx + hy * hy;
  return {c11 * hy / hx - c12 * hx / hy, c11 * hx / hy - c12 * hy / hx, c12 * l2 / (2 * hx * hy)};
}

PaperStock scaled_stock(const PaperStock& stock, double s) {
  PaperStock out = stock;
  out.youngs_modulus *= s;
  return out;
}

Spacing grid_spacing(const Sheet& sheet, const Grid& grid) {
  return {sheet.width / (grid.nx - 1), sheet.height / (grid.ny - 1)};
}

double vertex_mass(const PaperStock& stock, const Sheet& sheet, const Grid& grid, int i, int j) {
  const Spacing h = grid_spacing(sheet, grid);
  const double wx = (i == 0 || i == grid.nx - 1) ? 0.5 : 1.0;
  const double wy = (j == 0 || j == grid.ny - 1) ? 0.5 : 1.0;
  return stock.grammage * h.hx * h.hy * wx * wy;
}

double fundamental_frequency(const PaperStock& stock, const Sheet& sheet) {
  const double beta = 1.8751040687;
  return beta * beta * std::sqrt(stock.bending_stiffness() / stock.grammage) /
         (sheet.width * sheet.width);
}

std::vector<LatticeBond> provot_lattice(const Sheet& sheet, const Grid& grid) {
  const int nx = grid.nx, ny = grid.ny;
  const Spacing h = grid_spacing(sheet, grid);
  std::vector<LatticeBond> out;
  auto id = [nx](int i, int j) { return j * nx + i; };
  auto edge_share = [](int k, int n) { return (k == 0 || k == n - 1) ? 0.5 : 1.0; };
  // A diagonal bend spring stands for the cell of its middle vertex, hx × hy;
  // the middle vertices are the interior ones only, so the half cells of the
  // edge rows and of the free edge column (x = W) have no diagonal of their
  // own and are given to their neighbours' (×1.5; a side of three vertices,
  // whose one middle row carries both halves, ×2). Without this the
  // diagonals' share of D (C12 of C11, ~30% for ν ≈ 0.3) would be short by one
  // row of ny − 1: a strip of 6 rows sags 11% too far under its own weight (the
  // end-shear test). The spine column's half cell is the model's (low_side
  // false for x): a hinge carries no moment, the ghost column of a clamp
  // (bend.cpp) its own.
  auto diagonal_bend_share = [](int middle, int n, bool low_side) {
    const double low = (low_side && middle == 1) ? 0.5 : 0.0;
    const double high = middle == n - 2 ? 0.5 : 0.0;
    return 1.0 + low + high;
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (i + 1 < nx)
        out.push_back({id(i, j), id(i + 1, j), h.hx, SpringFamily::stretch_x, edge_share(j, ny)});
      if (j + 1 < ny)
        out.push_back({id(i, j), id(i, j + 1), h.hy, SpringFamily::stretch_y, edge_share(i, nx)});
      const double d = std::hypot(h.hx, h.hy);
      if (i + 1 < nx && j + 1 < ny) {
        out.push_back({id(i, j), id(i + 1, j + 1), d, SpringFamily::shear, 1.0});
        out.push_back({id(i + 1, j), id(i, j + 1), d, SpringFamily::shear, 1.0});
      }
      if (i + 2 < nx)
        out.push_back({id(i, j), id(i + 2, j), 2 * h.hx, SpringFamily::bend_x, edge_share(j, ny)});
      if (j + 2 < ny)
        out.push_back({id(i, j), id(i, j + 2), 2 * h.hy, SpringFamily::bend_y, edge_share(i, nx)});
      if (i + 2 < nx && j + 2 < ny) {
        const double share =
            diagonal_bend_share(i + 1, nx, false) * diagonal_bend_share(j + 1, ny, true);
        out.push_back({id(i, j), id(i + 2, j + 2), 2 * d, SpringFamily::bend_diag, share});
        out.push_back({id(i + 2, j), id(i, j + 2), 2 * d, SpringFamily::bend_diag, share});
      }
    }
  return out;
}

LatticeSprings membrane_lattice(const PaperStock& stock, const Spacing& h) {
  const double nu = stock.poisson_ratio;
  const double c11 = stock.membrane_stiffness() / (1 - nu * nu);
  return lattice_springs(c11, nu * c11, h.hx, h.hy);
}

LatticeSprings bending_lattice(const PaperStock& stock, const Spacing& h) {
  const double d = stock.bending_stiffness();
  return lattice_springs(d, stock.poisson_ratio * d, h.hx, h.hy);
}

}  // namespace pageturn::springs
