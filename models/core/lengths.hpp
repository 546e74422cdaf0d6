#pragma once
/// @file Giving a blended grid pose back the lengths of the poses it blends.
///
/// The turn cache serves a pointer between lattice poses by blending the four
/// poses around it (cache/store.hpp). Where they are one sheet turned a little,
/// the vertex-wise blend is a sheet too; where the curl moves between them, a
/// vertex-wise blend of positions is a chord across the curl, and the page
/// shrinks (up to a third of an edge, bench/served_strain). The sheet's lengths
/// blend well even there: each lattice pose keeps them, so their blend is what
/// the sheet between them keeps. GridLengths takes a blend and moves its free
/// vertices until every grid edge and both diagonals of every cell have the
/// blended length again: the constraint projection of position-based dynamics
/// (Müller et al. 2007), Gauss–Seidel sweeps outward from the held column and
/// back, each constraint moving its two ends along their chord. The diagonals
/// keep a cell from shearing. Bending is not constrained: the pose check that
/// follows (models/core/pose_check.hpp) decides whether the result is served.

#include <span>
#include <vector>

#include "models/core/sheet.hpp"
#include "models/core/vec.hpp"

namespace pageturn {

/// The length constraints of one grid: its edges and each cell's two diagonals.
class GridLengths {
 public:
  explicit GridLengths(Grid grid);
  const Grid& grid() const { return grid_; }
  /// Edges and diagonals: 2·nx·ny − nx − ny + 2·(nx − 1)(ny − 1).
  std::size_t size() const { return pairs_.size(); }

  /// The length of every constraint of @p vertices (grid order), into @p out.
  void measure(const std::vector<Vec3>& vertices, std::vector<double>& out) const;
  /// Adds @p weight × the constraint lengths of @p vertices to @p out (sized
  /// size(), zeroed by the caller): a blend of several poses' lengths.
  void accumulate(const std::vector<Vec3>& vertices, double weight, std::vector<double>& out) const;

  struct Result {
    int sweeps = 0;    ///< forward-and-back sweeps run
    double worst = 0;  ///< largest |ℓ/L − 1| after the last sweep
  };
  /// Moves the vertices of @p vertices not in @p fixed (indices) until each
  /// constraint's length is @p lengths' within @p tolerance (relative), or
  /// @p max_sweeps sweeps have run. With @p stack, no free vertex ends below
  /// z = 0. A pose already within tolerance is left as it is.
  Result restore(std::vector<Vec3>& vertices, std::span<const double> lengths,
                 std::span<const int> fixed, bool stack, double tolerance, int max_sweeps);

 private:
  struct Pair {
    int a, b;
  };
  double worst(const std::vector<Vec3>& vertices, std::span<const double> lengths) const;
  Grid grid_;
  std::vector<Pair> pairs_;  ///< column by column from the spine outward
  std::vector<double> inverse_mass_;
};

}  // namespace pageturn
