#include "models/core/lengths.hpp"

#include <algorithm>
#include <cmath>

namespace pageturn {

GridLengths::GridLengths(Grid grid) : grid_(grid) {
  const int nx = grid.nx, ny = grid.ny;
  auto at = [nx](int i, int j) { return j * nx + i; };
  const std::size_t x = static_cast<std::size_t>(nx), y = static_cast<std::size_t>(ny);
  pairs_.reserve(2 * x * y - x - y + 2 * (x - 1) * (y - 1));
  // Column by column from the spine, so that a forward sweep carries the held
  // column's position outward within one sweep.
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (j + 1 < ny) pairs_.push_back({at(i, j), at(i, j + 1)});
      if (i + 1 < nx) pairs_.push_back({at(i, j), at(i + 1, j)});
      if (i + 1 < nx && j + 1 < ny) {
        pairs_.push_back({at(i, j), at(i + 1, j + 1)});
        pairs_.push_back({at(i + 1, j), at(i, j + 1)});
      }
    }
  inverse_mass_.assign(static_cast<std::size_t>(grid.vertex_count()), 1.0);
}

void GridLengths::measure(const std::vector<Vec3>& v, std::vector<double>& out) const {
  out.resize(pairs_.size());
  for (std::size_t c = 0; c < pairs_.size(); ++c)
    out[c] =
        norm(v[static_cast<std::size_t>(pairs_[c].b)] - v[static_cast<std::size_t>(pairs_[c].a)]);
}

void GridLengths::accumulate(const std::vector<Vec3>& v, double weight,
                             std::vector<double>& out) const {
  for (std::size_t c = 0; c < pairs_.size(); ++c)
    out[c] += weight * norm(v[static_cast<std::size_t>(pairs_[c].b)] -
                            v[static_cast<std::size_t>(pairs_[c].a)]);
}

double GridLengths::worst(const std::vector<Vec3>& v, std::span<const double> lengths) const {
  double w = 0;
  for (std::size_t c = 0; c < pairs_.size(); ++c) {
    const double l =
        norm(v[static_cast<std::size_t>(pairs_[c].b)] - v[static_cast<std::size_t>(pairs_[c].a)]);
    w = std::max(w, std::abs(l / lengths[c] - 1));
  }
  return w;
}

GridLengths::Result GridLengths::restore(std::vector<Vec3>& v, std::span<const double> lengths,
                                         std::span<const int> fixed, bool stack, double tolerance,
                                         int max_sweeps) {
  std::fill(inverse_mass_.begin(), inverse_mass_.end(), 1.0);
  for (int k : fixed) inverse_mass_[static_cast<std::size_t>(k)] = 0;
  auto project = [&](std::size_t c) {
    const auto a = static_cast<std::size_t>(pairs_[c].a), b = static_cast<std::size_t>(pairs_[c].b);
    const double wa = inverse_mass_[a], wb = inverse_mass_[b];
    if (wa + wb == 0) return;
    const Vec3 d = v[b] - v[a];
    const double l = norm(d);
    if (!(l > 0)) return;  // coincident ends: no direction to move them along
    const Vec3 move = ((l - lengths[c]) / (l * (wa + wb))) * d;
    v[a] = v[a] + wa * move;
    v[b] = v[b] - wb * move;
  };
  Result r;
  r.worst = worst(v, lengths);
  while (r.worst > tolerance && r.sweeps < max_sweeps) {
    for (std::size_t c = 0; c < pairs_.size(); ++c) project(c);
    for (std::size_t c = pairs_.size(); c-- > 0;) project(c);
    if (stack)
      for (std::size_t k = 0; k < v.size(); ++k)
        if (inverse_mass_[k] > 0) v[k].z = std::max(v[k].z, 0.0);
    ++r.sweeps;
    // The largest error does not fall at every sweep (Gauss–Seidel lowers a
    // sum of squares); measured every other sweep, where it costs a third of one.
    if (r.sweeps % 2 == 0 || r.sweeps == max_sweeps) r.worst = worst(v, lengths);
  }
  return r;
}

}  // namespace pageturn
