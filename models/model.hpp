#pragma once
/// @file The page-model interface and the factory by name (DESIGN.md, "The models").

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "models/pose.hpp"
#include "models/sheet.hpp"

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
  /// default, solved_grid() (a side of more than kSpringPhysicsSide vertices
  /// is solved on kSpringPhysicsSide). CLI: --physics-grid.
  std::optional<Grid> physics_grid = std::nullopt;
};

/// The mass-spring models' default physics resolution: an output grid with a
/// side of more than this many vertices is solved with that side at this many
/// and resampled (as fem-shell samples a grid finer than its 16-element mesh).
/// Why 26: the grid the screen needs is not the grid the paper's physics needs.
/// A 100×100 spring sheet costs a 30,000-unknown sparse factorization (~200 ms
/// here) per Newton iteration, 2–10 s per pose; solved on 26×26 its poses are
/// within 0.6 mm RMS (spring-dihedral) of the 100×100 sheet's across a turn, and
/// spring-bend's within 1–7 mm where the turn is not bistable, the cantilever's
/// sag within 0.16% W of the heavy elastica, at 40–150 ms per pose
/// (`bench/spring_resample_error`; on 34×34: 0.2 mm, but 95–420 ms).
/// `--physics-grid NXxNY` with the output grid itself solves the full sheet.
inline constexpr int kSpringPhysicsSide = 26;

/// True for spring-basic, spring-bend and spring-dihedral.
bool is_spring_model(std::string_view name);

/// The grid model @p name is solved on with options @p o: o.physics_grid when
/// set, else for a mass-spring model o.grid with each side capped at
/// kSpringPhysicsSide; o.grid for every other model.
Grid solved_grid(std::string_view name, const ModelOptions& o);

/// True when model @p name with options @p o is solved on another grid than
/// its output grid (make_model then builds a ResampledModel).
inline bool solved_on_another_grid(std::string_view name, const ModelOptions& o) {
  return solved_grid(name, o) != o.grid;
}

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
  /// key (DESIGN.md, "Turn cache") so that a cache made by another solver or
  /// tolerance is refused. Geometric models are closed forms (tolerance 0);
  /// physical models override both.
  virtual std::string solver() const { return "closed-form"; }
  virtual double tolerance() const { return 0.0; }

  const ModelOptions& options() const { return options_; }
  const Sheet& sheet() const { return options_.sheet; }
  const Grid& grid() const { return options_.grid; }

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

 private:
  friend class ResampledModel;  // calls its inner model's pose_bottom()
  ModelOptions options_;
};

/// The names of all eight models, in the survey's order.
std::span<const std::string_view> model_names();
/// The names make_model can build in this build.
std::span<const std::string_view> available_model_names();
/// True for the geometric models served live (DESIGN.md table).
bool is_live_model(std::string_view name);

/// Builds the model called @p name.
/// @throws InvalidInput for an unknown name (the message lists the valid names)
///         or invalid options (sheet, grid, paper stock).
std::unique_ptr<PageModel> make_model(std::string_view name, const ModelOptions& options);

}  // namespace pageturn
