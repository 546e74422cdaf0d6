#include "models/shell/mesh.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace pageturn::shell {

ShellMesh::ShellMesh(double length, double width, int ex, int ey)
    : length_(length), width_(width), ex_(ex), ey_(ey) {
  assert(length > 0 && width > 0 && ex >= 1 && ey >= 1);
  const int ni = 2 * ex + 1, nj = 2 * ey + 1;
  lattice_node_.assign(static_cast<std::size_t>(ni) * nj, -1);
  for (int J = 0; J < nj; ++J) {
    for (int I = 0; I < ni; ++I) {
      if (I % 2 == 1 && J % 2 == 1) continue;
      lattice_node_[static_cast<std::size_t>(J) * ni + I] = static_cast<int>(rest_.size());
      lattice_.push_back({I, J});
      rest_.emplace_back(length * I / (ni - 1), width * J / (nj - 1));
    }
  }
  for (int f = 0; f < ey; ++f) {
    for (int e = 0; e < ex; ++e) {
      const int I = 2 * e, J = 2 * f;
      elements_.push_back({node_at(I, J), node_at(I + 2, J), node_at(I + 2, J + 2),
                           node_at(I, J + 2), node_at(I + 1, J), node_at(I + 2, J + 1),
                           node_at(I + 1, J + 2), node_at(I, J + 1)});
    }
  }
}

int ShellMesh::node_at(int I, int J) const {
  const int ni = 2 * ex_ + 1, nj = 2 * ey_ + 1;
  if (I < 0 || J < 0 || I >= ni || J >= nj) return -1;
  return lattice_node_[static_cast<std::size_t>(J) * ni + I];
}

void ShellMesh::locate(double X, double Y, int& element, double& xi, double& eta) const {
  const double hx = length_ / ex_, hy = width_ / ey_;
  const int e = std::clamp(static_cast<int>(std::floor(X / hx)), 0, ex_ - 1);
  const int f = std::clamp(static_cast<int>(std::floor(Y / hy)), 0, ey_ - 1);
  element = f * ex_ + e;
  xi = std::clamp(2 * (X - e * hx) / hx - 1, -1.0, 1.0);
  eta = std::clamp(2 * (Y - f * hy) / hy - 1, -1.0, 1.0);
}

std::vector<GridSample> grid_samples(const ShellMesh& mesh, int nx, int ny) {
  std::vector<GridSample> out(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      GridSample& g = out[static_cast<std::size_t>(j) * nx + i];
      double xi = 0, eta = 0;
      mesh.locate(mesh.length() * i / (nx - 1), mesh.width() * j / (ny - 1), g.element, xi, eta);
      g.w = shape(xi, eta).w;
    }
  }
  return out;
}

}  // namespace pageturn::shell
