#include "models/model.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include "models/cone.hpp"
#include "models/cylinder.hpp"
#include "models/error.hpp"
#include "models/fem_shell.hpp"
#include "models/peel2d.hpp"
#include "models/peel3d.hpp"
#include "models/resample.hpp"
#include "models/spring_basic.hpp"
#include "models/spring_bend.hpp"
#include "models/spring_dihedral.hpp"

namespace pageturn {

namespace {

constexpr std::array<std::string_view, 8> kNames{
    "peel2d", "peel3d", "cylinder", "cone",
    "spring-basic", "spring-bend", "spring-dihedral", "fem-shell"};
constexpr std::array<std::string_view, 8> kAvailable{"peel2d", "peel3d", "cylinder", "cone",
                                                   "spring-basic", "spring-bend",
                                                   "spring-dihedral", "fem-shell"};
/// The geometric models, served live (DESIGN.md table); the rest come from the cache.
constexpr std::array<std::string_view, 4> kLive{"peel2d", "peel3d", "cylinder", "cone"};

std::string join(std::span<const std::string_view> names) {
  std::string out;
  for (auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

/// Mirror y ↦ H − y of a bottom-corner pose, giving the top-corner pose. Grid rows
/// swap (row j of the result is row ny−1−j mirrored), which keeps each vertex's
/// texture coordinate and the triangles' winding as they were.
void mirror_to_top(const Sheet& sheet, Pose& pose) {
  const double h = sheet.height;
  auto flip = [h](Vec3& p) { p.y = h - p.y; };
  if (pose.kind == PoseKind::grid) {
    const int nx = pose.grid.nx, ny = pose.grid.ny;
    for (int j = 0; j < ny / 2; ++j) {
      std::swap_ranges(pose.vertices.begin() + j * nx, pose.vertices.begin() + (j + 1) * nx,
                       pose.vertices.begin() + (ny - 1 - j) * nx);
    }
    for (auto& v : pose.vertices) flip(v);
  }
  for (auto& poly : pose.polygons) {
    for (auto& p : poly.points) flip(p);
    for (auto& t : poly.uv) t.y = 1.0 - t.y;
    std::reverse(poly.points.begin(), poly.points.end());
    std::reverse(poly.uv.begin(), poly.uv.end());
  }
  if (pose.crease.present) {
    pose.crease.from.y = h - pose.crease.from.y;
    pose.crease.to.y = h - pose.crease.to.y;
  }
}

}  // namespace

bool finite(const Pose& pose) {
  for (const auto& v : pose.vertices)
    if (!finite(v)) return false;
  for (const auto& poly : pose.polygons) {
    for (const auto& p : poly.points)
      if (!finite(p)) return false;
    for (const auto& t : poly.uv)
      if (!finite(t)) return false;
  }
  return finite(pose.target.position);
}

PageModel::PageModel(ModelOptions options) : options_(std::move(options)) {
  validate(options_.sheet);
  validate(options_.grid);
  (void)paper_stock(options_.paper);
}

Target PageModel::make_target(const Pointer& pointer) const {
  return target_for(options_.sheet, pointer);
}

void PageModel::pose(const Pointer& pointer, Pose& out) {
  const Target target = make_target(pointer);
  out.grid = options_.grid;
  out.target = target;
  out.iterations = 1;
  out.rows_identical = false;
  out.crease.present = false;
  pose_bottom(target, out);
  out.progress =
      std::clamp((options_.sheet.width - target.position.x) / (2 * options_.sheet.width), 0.0, 1.0);
  if (target.corner == Corner::top) mirror_to_top(options_.sheet, out);
}

void PageModel::pose_free(Pose& out) {
  // A geometric model has no gravity: the free page lies at rest.
  pose(Pointer{options_.sheet.width, 0.0, Corner::bottom}, out);
}

void PageModel::describe_free_corner(const Vec3& corner, Pose& out) const {
  out.target = Target{};
  out.target.planar = {corner.x, corner.y};
  out.target.position = corner;
  out.crease.present = false;
  out.rows_identical = false;
  const double w = options_.sheet.width;
  out.progress = std::clamp((w - corner.x) / (2 * w), 0.0, 1.0);
}

std::span<const std::string_view> model_names() { return kNames; }
std::span<const std::string_view> available_model_names() { return kAvailable; }

bool is_live_model(std::string_view name) {
  return std::find(kLive.begin(), kLive.end(), name) != kLive.end();
}

bool is_spring_model(std::string_view name) {
  return name == "spring-basic" || name == "spring-bend" || name == "spring-dihedral";
}

Grid solved_grid(std::string_view name, const ModelOptions& o) {
  if (o.physics_grid) return *o.physics_grid;
  if (!is_spring_model(name)) return o.grid;
  return Grid{std::min(o.grid.nx, kSpringPhysicsSide), std::min(o.grid.ny, kSpringPhysicsSide)};
}

std::unique_ptr<PageModel> make_model(std::string_view name, const ModelOptions& options) {
  if (const Grid physics = solved_grid(name, options); physics != options.grid) {
    if (!is_spring_model(name)) {
      fail_input("a physics grid applies to the mass-spring models only (spring-basic, "
                 "spring-bend, spring-dihedral), not to '" + std::string(name) + "'");
    }
    validate(physics, "physics grid");
    ModelOptions inner = options;
    inner.grid = physics;
    inner.physics_grid = physics;  // solved on that grid itself, not capped again
    return std::make_unique<ResampledModel>(options, make_model(name, inner));
  }
  if (name == "peel2d") return std::make_unique<Peel2d>(options);
  if (name == "peel3d") return std::make_unique<Peel3d>(options);
  if (name == "cylinder") return std::make_unique<Cylinder>(options);
  if (name == "cone") return std::make_unique<Cone>(options);
  if (name == "spring-basic") return std::make_unique<SpringBasic>(options);
  if (name == "spring-bend") return std::make_unique<SpringBend>(options);
  if (name == "spring-dihedral") return std::make_unique<SpringDihedral>(options);
  if (name == "fem-shell") return std::make_unique<FemShell>(options);
  if (std::find(kNames.begin(), kNames.end(), name) != kNames.end()) {
    fail_input("model '" + std::string(name) + "' is not available in this build yet; available: " +
               join(kAvailable));
  }
  fail_input("unknown model '" + std::string(name) + "'; valid models: " + join(kNames));
}

}  // namespace pageturn
