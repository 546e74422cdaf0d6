#pragma once
/// @file The rectangular mesh of 8-node elements that models the sheet (survey
/// Fig. 12), and its map to the output grid (docs/architecture.md, "Coordinates").
///
/// Nodes live on a (2·ex + 1) × (2·ey + 1) lattice over [0, L] × [0, B]: lattice
/// point (I, J) is at (L·I/(2ex), B·J/(2ey)); it is a node unless I and J are both
/// odd (the element centres, which the serendipity element does not have). Element
/// (e, f) has corners at lattice (2e, 2f) … (2e+2, 2f+2) and mid-side nodes between,
/// numbered as the survey's Table (corners counter-clockwise from (−1, −1), then
/// the mid-sides bottom, right, top, left). Neighbouring elements share the three
/// nodes of their common side (Section 5.1), which makes the surface continuous.
///
/// Output grid (nx × ny vertices): the page model uses ex = ⌈(nx − 1)/2⌉ and
/// ey = ⌈(ny − 1)/2⌉ elements, at most kMaxElementsPerSide (below). For odd nx, ny
/// up to 33 every grid vertex is a lattice point
/// and the corner and mid-side nodes are output as they are; the element centres
/// (and, for even nx or ny, every vertex) are the element's serendipity
/// interpolation (eq. 21) at the vertex's rest position, so the grid always shows
/// the finite-element surface itself, never a separate fit.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "models/shell/shape.hpp"

namespace pageturn::shell {

class ShellMesh {
 public:
  /// @pre length, width > 0; ex, ey ≥ 1.
  ShellMesh(double length, double width, int ex, int ey);

  double length() const { return length_; }
  double width() const { return width_; }
  int elements_x() const { return ex_; }
  int elements_y() const { return ey_; }
  int element_count() const { return ex_ * ey_; }
  int node_count() const { return static_cast<int>(rest_.size()); }

  /// Node at lattice point (I, J), or −1 for an element centre or out of range.
  int node_at(int I, int J) const;
  /// Lattice coordinates of a node.
  std::array<int, 2> lattice_of(int node) const { return lattice_[node]; }
  /// Rest position (X, Y) of a node.
  const Eigen::Vector2d& rest(int node) const { return rest_[node]; }
  /// The eight nodes of element k (= f·ex + e) in the survey's order.
  const std::array<int, kNodes>& element(int k) const { return elements_[k]; }

  /// The element containing rest point (X, Y) (clamped to the sheet) and the local
  /// coordinates (ξ, η) of the point in it.
  void locate(double X, double Y, int& element, double& xi, double& eta) const;

 private:
  double length_, width_;
  int ex_, ey_;
  std::vector<int> lattice_node_;  // (2ey+1) × (2ex+1), −1 at centres
  std::vector<std::array<int, 2>> lattice_;
  std::vector<Eigen::Vector2d> rest_;
  std::vector<std::array<int, kNodes>> elements_;
};

/// Interpolation weights of one output vertex: the element it lies in and the
/// eight shape-function values there.
struct GridSample {
  int element = 0;
  std::array<double, kNodes> w{};
};

/// Samples for an nx × ny output grid over the mesh's rectangle (grid order,
/// index j·nx + i, rest position (L·i/(nx−1), B·j/(ny−1))).
std::vector<GridSample> grid_samples(const ShellMesh& mesh, int nx, int ny);

/// Most elements along one side of the page. Beyond it the mesh stops growing
/// with the output grid and the grid is sampled from the element surface: the
/// heavy-elastica error is already 0.1 % of the page width at 5 elements
/// (tests/models/shell/test_references.cpp), and a 16 × 16 mesh (≈ 4,000 dofs) factorises in
/// ≈ 0.1 s where the 50 × 50 mesh of a 100 × 100 grid (38,000 dofs) takes ≈ 5 s,
/// which no Newton method can afford per iteration within 10 s per pose.
inline constexpr int kMaxElementsPerSide = 16;

/// Number of elements along a side for an output grid side of @p vertices:
/// ⌈(vertices − 1)/2⌉, at most kMaxElementsPerSide.
inline int elements_for(int vertices) {
  const int e = vertices <= 2 ? 1 : vertices / 2;
  return e < kMaxElementsPerSide ? e : kMaxElementsPerSide;
}

}  // namespace pageturn::shell
