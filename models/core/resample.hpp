#pragma once
/// @file Solving a physical model on one grid and handing out its pose on
/// another (docs/architecture.md, "Skip what the scene does not need").
///
/// The grid a client asks for is the resolution it draws; the grid a mass-spring
/// model is solved on sets its discretization error and its cost. At 100×100 a
/// spring sheet's Newton iteration costs a sparse factorization of 30,000 unknowns
/// (~200 ms here, tools/spring_step_costs), while its sag already agrees with the
/// heavy elastica to a fraction of a per cent of the page's width on a grid of a
/// few hundred vertices (docs/results.md, "Solved on a physics grid, drawn on 100×100").
/// ResampledModel solves on the physics grid and interpolates the pose onto the
/// output grid, as fem-shell does with its 8-node elements (models/shell/mesh.hpp,
/// elements_for). What it costs in accuracy is measured against the model solved on
/// the output grid itself (bench/spring_resample_error).
///
/// The interpolation is tensor-product Catmull–Rom (the cubic Hermite spline whose
/// tangents are central differences): it passes through every physics vertex, so
/// the held corner stays on its target and the spine column where the spine holds
/// it; it reproduces quadratic surfaces exactly (its error is O(h³) for a smooth
/// sheet, h the physics spacing; tests/models/core/test_resample.cpp measures the
/// order) and is C¹, so the shading of the drawn mesh has no creases at the physics
/// grid's lines, which bilinear interpolation would put there. At the border the
/// missing neighbour is the quadratic through the last three nodes, extrapolated
/// (which keeps both the exactness for quadratics and the order there). Only the
/// support needs a correction: a cubic may dip below the stack (z = 0) near the
/// line where the sheet lifts off it, by a fraction of the sag between two physics
/// vertices, so with `--support stack` z is clamped at 0.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "models/core/model.hpp"

namespace pageturn {

/// Interpolates vertex vectors of one grid (both spanning the same sheet, in
/// grid order) at the vertices of another. Used by ResampledModel and by the
/// server's cached models served at another grid (cache/store.hpp).
class GridResampler {
 public:
  /// cubic: the C¹ Catmull–Rom spline through the nodes (the default);
  /// linear: the polyline through them, which cannot overshoot where the sheet
  /// curls within a cell (the served path's fallback, cache/store.hpp).
  enum class Interpolation { cubic, linear };
  /// @p stack: the sheet lies on the stack (Support::stack), so no resampled
  /// vertex may be below z = 0: z is clamped there (see the file comment).
  GridResampler(Grid from, Grid to, bool stack = false,
                Interpolation interpolation = Interpolation::cubic);
  const Grid& from() const { return from_; }
  const Grid& to() const { return to_; }
  /// @p in has from().vertex_count() entries; @p out is resized to to()'s.
  /// z clamped at 0 when made for the stack.
  /// Separable: along x for each row of @p in, then along y (4 taps each, not
  /// 16 per output vertex). Not thread-safe (a scratch buffer): one per model.
  void resample(const std::vector<Vec3>& in, std::vector<Vec3>& out);

  /// The four node indices and weights of one output coordinate along a line
  /// of @p n nodes (weights sum to 1; a border's ghost folded in).
  struct Taps {
    int node[4];
    double weight[4];
  };

 private:
  Grid from_, to_;
  bool stack_ = false;
  std::vector<Taps> x_, y_;
  std::vector<Vec3> rows_;  ///< from.ny rows of to.nx: the x pass
};

/// A model solved on ModelOptions::physics_grid whose poses are resampled onto
/// ModelOptions::grid. Made by make_model() when the two differ (mass-spring
/// models only).
class ResampledModel : public PageModel {
 public:
  /// @p inner: the model made with grid = options.physics_grid.
  ResampledModel(const ModelOptions& options, std::unique_ptr<PageModel> inner);

  std::string_view name() const override { return inner_->name(); }
  PoseKind kind() const override { return PoseKind::grid; }
  void pose_free(Pose& out) override;
  void reject_pose() override;
  void set_progress(std::function<void(const Progress&)> report, double seconds) override;
  /// The physics grid's spacing: the resampled sheet is no finer than it.
  double resolved_spacing() const override;
  /// The inner model's solver and the grid it runs on, e.g. "newton@34x34": a
  /// turn cache made this way is not the model solved on the output grid, and
  /// the cache key (which records the solver) must say so.
  std::string solver() const override;
  double tolerance() const override { return inner_->tolerance(); }
  /// The model that is solved (for benchmarks and tests).
  PageModel& inner() { return *inner_; }

 protected:
  void pose_bottom(const Target& target, Pose& out) override;
  /// reachable_target_for: a target the sheet reaches without stretching.
  Target make_target(const Pointer& pointer) const override;

 private:
  void resample_into(Pose& out);
  std::unique_ptr<PageModel> inner_;
  GridResampler resampler_;
  Pose inner_pose_;
};

}  // namespace pageturn
