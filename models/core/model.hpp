#pragma once
/// @file The page-model interface and the options every model takes. The models
/// by name, and the factory, are in models/registry.hpp.

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "models/core/pose.hpp"
#include "models/core/pose_check.hpp"
#include "models/core/sheet.hpp"

namespace pageturn {

/// How the spine column is held (physical models; geometric models always keep
/// the spine column on the Y axis).
enum class Spine : unsigned char { hinged, clamped };
/// Whether the pages beneath hold the sheet up (no vertex below z = 0).
enum class Support : unsigned char { stack, none };

struct ModelOptions {
  Sheet sheet;
  Grid grid;
  std::string paper = "office80";
  Spine spine = Spine::hinged;
  Support support = Support::stack;
  // Physical models only (geometric models ignore these). 0 means "the model's
  // default", which each model documents and reports through solver()/tolerance().
  /// "fast" (static Newton on the total energy) or "survey" (the survey's own
  /// integrator: explicit Euler, BDF2 or Newmark). CLI: --solver.
  std::string solver = "fast";
  /// Integration time step of the survey integrators, s. CLI: --dt.
  double time_step = 0;
  /// At rest when every free vertex's residual force is at most tolerance × its
  /// weight (and, for the integrators, its speed ≤ tolerance × 1 m/s). CLI: --tol.
  double tolerance = 0;
  /// Iteration budget per pose (Newton iterations or time steps).
  int max_iterations = 0;
  /// Multiplies the stock's Young's modulus (stability sweeps, ×0.1 … ×10).
  double stiffness_scale = 1;
  /// Mass-spring models only: solve on this grid and resample each pose onto
  /// `grid` (resample.hpp). Equal to `grid`: solve on `grid` itself. None: the
  /// default, solved_grid() in registry.hpp (each side capped at the model's
  /// ModelInfo::physics_side). CLI: --physics-grid.
  std::optional<Grid> physics_grid = std::nullopt;
};

/// Throws InvalidInput unless the options only the physical models read are in
/// range: solver "fast" or "survey", time step in [0, 1] s and tolerance in
/// [0, 1) (0: the model's default), max iterations in [0, 1e8], stiffness scale
/// in [1e-3, 1e3]. The geometric models ignore these options.
void validate_physical_options(const ModelOptions& o);

/// One page model. Geometric models are pure functions of (sheet, pointer);
/// physical ones hold state and warm-start from their previous pose, so pose()
/// is not const. Not thread-safe: one instance per session or thread.
class PageModel {
 public:
  explicit PageModel(ModelOptions options);
  virtual ~PageModel() = default;
  PageModel(const PageModel&) = delete;
  PageModel& operator=(const PageModel&) = delete;

  virtual std::string_view name() const = 0;
  virtual PoseKind kind() const = 0;

  /// Poses the sheet with the held corner driven to the pointer's target. Writes
  /// into @p out, reusing its buffers (no allocation once warmed up).
  /// @throws InvalidInput for a non-finite pointer.
  void pose(const Pointer& pointer, Pose& out);

  /// Poses the sheet with nothing but spine, support and gravity acting on it.
  /// Geometric models have no gravity: they lie flat at rest.
  virtual void pose_free(Pose& out);

  /// The solver and the tolerance it converges to, recorded in the turn cache's
  /// key (docs/architecture.md, "Turn cache") so that a cache made by another
  /// solver or tolerance is refused. Geometric models are closed forms
  /// (tolerance 0); physical models override both.
  virtual std::string solver() const { return "closed-form"; }
  virtual double tolerance() const { return 0.0; }

  /// Checks every pose against @p bounds before pose() or pose_free() hands it
  /// out (make_model() sets the stock's bounds on every physical model): a pose
  /// that breaks one is rejected (reject_pose()) and SolveError names the bound.
  /// None: unchecked (the geometric models, a model's internal coarse model).
  void set_pose_bounds(std::optional<PoseBounds> bounds) { bounds_ = bounds; }
  const std::optional<PoseBounds>& pose_bounds() const { return bounds_; }
  /// Goes back to the state before the last pose (a physical model's warm
  /// start), after that pose failed its check. Stateless models: nothing.
  virtual void reject_pose() {}
  /// The spacing, m, this model's poses resolve the sheet at, when coarser than
  /// its grid's (a resampled physics sheet); 0: its grid's. The strain bound of
  /// the pose check scales with it (strain_bound()).
  virtual double resolved_spacing() const { return 0.0; }

  /// How far a long solve has got: the time steps (or iterations) taken, the
  /// budget, and what stands between the state and rest.
  struct Progress {
    long steps = 0, budget = 0;
    double residual = 0;  ///< largest residual force, in a vertex's weight
    double speed = 0;     ///< fastest vertex, m/s
  };
  /// Reports a survey integrator's run (`pageturn solve --progress`): once
  /// after its first 1,024 steps, then at most every @p seconds of wall time.
  /// Empty: none. Models whose solves take no long time steps ignore it.
  virtual void set_progress(std::function<void(const Progress&)> report, double seconds) {
    (void)report;
    (void)seconds;
  }

  const ModelOptions& options() const { return options_; }
  const Sheet& sheet() const { return options_.sheet; }
  const Grid& grid() const { return options_.grid; }

  /// pose_bottom() of this model, for a model that wraps another
  /// (ResampledModel): the target is already in the bottom-corner frame and
  /// the result is not mirrored.
  void pose_in_bottom_frame(const Target& target, Pose& out) { pose_bottom(target, out); }

 protected:
  /// Poses for a target in the bottom-corner frame; pose() mirrors the result
  /// for the top corner. Implementations fill kind, vertices or polygons, crease
  /// (in the bottom-corner frame) and iterations; pose() fills the rest.
  virtual void pose_bottom(const Target& target, Pose& out) = 0;
  /// The target for a pointer: the shared target_for() by default; peel2d, which
  /// is flat, uses the planar one.
  virtual Target make_target(const Pointer& pointer) const;
  /// For a physical model's pose_free(): the target, progress and flags of a
  /// pose whose corner came to rest at @p corner by itself.
  void describe_free_corner(const Vec3& corner, Pose& out) const;
  /// With pose bounds set: checks @p out (grid @p grid, bottom-corner frame or
  /// book, the bounds are symmetric; @p held: the pointer holds the bottom
  /// corner, whose edges have the grip's bound); on a broken bound calls
  /// reject_pose() and throws SolveError naming it.
  void verify(const Pose& out, const Grid& grid, bool held);
  /// The first pose bound @p vertices (grid @p grid) break, judged as verify()
  /// judges them (this model's bounds at its resolved spacing; @p held: the
  /// bottom corner is held); empty when none or no bounds are set.
  std::string broken_bound(const std::vector<Vec3>& vertices, const Grid& grid, bool held) const;

 private:
  ModelOptions options_;
  std::optional<PoseBounds> bounds_;
};

}  // namespace pageturn
