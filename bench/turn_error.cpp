// Run time against error, every model on the same drags (issue "Run time against
// error"): how far from a real page each model is, and what a pose costs.
//
// The reference is the most faithful model, fem-shell, on a fine mesh, posed
// along fixed drags that cover the turn — the bottom corner low and lifted, the
// bottom corner pulled from mid-height, the top corner — each forward over the
// spine and back, warm-started pose to pose as a reader's drag is. Its own
// convergence is shown by the same drags on one more refinement and at a
// tighter tolerance (rows "reference: ...").
//
// Every model then poses the same pointers: the geometric ones at grids up to
// 100 x 100, the mass-spring ones at their grids (resampled from the physics
// grid above 26), fem-shell at coarser meshes, and the served path — the turn
// cache's table at several lattice densities, served at the viewer's grid, f32
// and q16. A pose is compared with the reference on common material
// coordinates: each pose is resampled onto the reference's grid (the C¹ cubic
// of models/core/resample.hpp), so grids of any size compare, and the distance
// of each reference vertex to its counterpart is the error. RMS and largest
// over every vertex of every compared pose, in mm and % of W. A pose whose far
// corner (the one not held) is more than 45° about the spine from the
// reference's (one standing, the other flopped over or still lying) is on
// another branch of the late-turn flop: counted apart, and
// left out of the RMS and largest (the "all" largest keeps it). peel2d lies
// flat: its flap is not compared in 3D (n/a), only timed.
//
// CPU time per pose is the thread's CPU time around pose(), median and 95th
// percentile over every pose of every drag.
//
// usage: turn_error [--quick|--tiny] [--csv FILE]   (the CSV; stdout without --csv)
//   --quick: a coarser reference and fewer poses (a few minutes);
//   --tiny: the smallest run that exercises every row (the report's test: two drags).
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "cache/lattice.hpp"
#include "cache/precompute.hpp"
#include "cache/store.hpp"
#include "models/core/error.hpp"
#include "models/core/resample.hpp"
#include "models/registry.hpp"
#include "protocol/frame.hpp"

using namespace pageturn;

namespace {

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Drag {
  std::string name;
  std::vector<Pointer> pointers;
  int lead = 0;  ///< the first poses lift the corner from rest: not compared
};

/// Poses that lift the held corner from where it rests to the drag's start.
constexpr int kLead = 4;

/// From rest, the corner lifted to the pointer's height in kLead poses; then
/// forward from the page's outer edge over the spine to the far side, and
/// back, @p steps poses each way, the pointer at height @p y.
Drag make_drag(const std::string& name, const Sheet& s, double y, Corner corner, int steps) {
  Drag d{name, {}, kLead};
  const double rest_y = corner == Corner::top ? s.height : 0;
  for (int k = 1; k <= kLead; ++k) {
    const double t = static_cast<double>(k) / (kLead + 1);
    d.pointers.push_back({s.width * (1 - 0.03 * t), rest_y + (y - rest_y) * t, corner});
  }
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k < steps; ++k) {
      double t = static_cast<double>(k) / (steps - 1);
      if (pass == 1) t = 1 - t;
      d.pointers.push_back({s.width * (0.97 - 1.9 * t), y, corner});
    }
  return d;
}

std::vector<Drag> drags(const Sheet& s, int steps, bool two) {
  if (two)
    return {make_drag("bottom corner lifted", s, 0.15 * s.height, Corner::bottom, steps),
            make_drag("top corner", s, 0.97 * s.height, Corner::top, steps)};
  return {make_drag("bottom corner low", s, 0.02 * s.height, Corner::bottom, steps),
          make_drag("bottom corner lifted", s, 0.15 * s.height, Corner::bottom, steps),
          make_drag("pulled from mid-height", s, 0.5 * s.height, Corner::bottom, steps),
          make_drag("top corner", s, 0.97 * s.height, Corner::top, steps)};
}

/// One model's poses over every drag, on its own grid (empty: did not converge).
struct Posed {
  std::vector<std::vector<std::vector<Vec3>>> poses;  // [drag][pose]
  std::vector<double> cpu_seconds;                    // every pose
  int failed = 0;
  bool flat = false;
  Grid grid;
};

/// Poses every drag with a fresh model from @p make each (warm-started along
/// the drag); @p transform, when given, changes each grid pose after it is
/// timed (the served path's encoding).
/// A pose that is a pure function of the pointer (geometric models, a
/// table) is timed over kRepeats calls, since one call is near the clock's own
/// cost; a physical model's pose warm-starts the next and is timed once.
constexpr int kRepeats = 64;

Posed pose_all(const std::function<std::unique_ptr<PageModel>()>& make,
               const std::vector<Drag>& all, const std::function<void(Pose&)>& transform = nullptr,
               bool stateless = false) {
  Posed out;
  out.poses.resize(all.size());
  Pose pose;
  for (std::size_t d = 0; d < all.size(); ++d) {
    auto model = make();
    out.grid = model->grid();
    for (const Pointer& p : all[d].pointers) {
      const double t0 = thread_cpu_seconds();
      try {
        model->pose(p, pose);
        if (stateless) {
          for (int r = 1; r < kRepeats; ++r) model->pose(p, pose);
          out.cpu_seconds.push_back((thread_cpu_seconds() - t0) / kRepeats);
        }
      } catch (const SolveError&) {
        out.cpu_seconds.push_back(thread_cpu_seconds() - t0);
        ++out.failed;
        out.poses[d].emplace_back();
        continue;
      }
      if (!stateless) out.cpu_seconds.push_back(thread_cpu_seconds() - t0);
      if (pose.kind != PoseKind::grid) {
        out.flat = true;
        out.poses[d].emplace_back();
        continue;
      }
      if (transform) transform(pose);
      out.poses[d].push_back(pose.vertices);
    }
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(at);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (at - static_cast<double>(lo));
}

struct Row {
  std::string family, model, config;
  int poses = 0, failed = 0, compared = 0, other_branch = 0;
  double median_us = 0, p95_us = 0;
  double rms_mm = 0, max_mm = 0, all_max_mm = 0;
  bool flat = false;
};

/// The poses the models are judged on: [drag][pose], false where the
/// reference is not settled (empty: every pose).
using Settled = std::vector<std::vector<bool>>;

/// @p model's poses against the reference's, on the reference's grid, over
/// the poses @p settled keeps (past each drag's lead).
Row compare(const std::string& family, const std::string& model, const std::string& config,
            const Posed& m, const Posed& ref, const std::vector<Drag>& all,
            const Settled& settled = {}) {
  Row r{family, model, config};
  r.failed = m.failed;
  r.flat = m.flat;
  r.median_us = percentile(m.cpu_seconds, 0.5) * 1e6;
  r.p95_us = percentile(m.cpu_seconds, 0.95) * 1e6;
  for (const auto& d : m.poses) r.poses += static_cast<int>(d.size());
  if (m.flat) return r;
  GridResampler onto(m.grid, ref.grid, true);
  std::vector<Vec3> resampled;
  double sum = 0;
  long n = 0;
  const Grid g = ref.grid;
  for (std::size_t d = 0; d < all.size(); ++d)
    for (std::size_t k = static_cast<std::size_t>(all[d].lead); k < all[d].pointers.size(); ++k) {
      if (!settled.empty() && !settled[d][k]) continue;
      const auto& want = ref.poses[d][k];
      const auto& got = m.poses[d][k];
      if (want.empty() || got.empty()) continue;
      if (m.grid == g) {
        resampled = got;
      } else {
        onto.resample(got, resampled);
      }
      // The far corner: the outer corner the reader does not hold.
      const bool top = all[d].pointers[k].corner == Corner::top;
      const std::size_t far =
          top ? static_cast<std::size_t>(g.nx - 1) : static_cast<std::size_t>(g.vertex_count() - 1);
      // Its angle about the spine: 0 lying on the right, π/2 standing, π
      // flopped over to the left. More than 45° apart: another branch.
      auto angle = [](const Vec3& v) { return std::atan2(std::max(v.z, 0.0), v.x); };
      const bool other = std::abs(angle(want[far]) - angle(resampled[far])) > std::numbers::pi / 4;
      double worst = 0, s2 = 0;
      for (std::size_t i = 0; i < want.size(); ++i) {
        const double e = norm(want[i] - resampled[i]);
        worst = std::max(worst, e);
        s2 += e * e;
      }
      r.all_max_mm = std::max(r.all_max_mm, worst * 1e3);
      if (other) {
        ++r.other_branch;
        continue;
      }
      ++r.compared;
      r.max_mm = std::max(r.max_mm, worst * 1e3);
      sum += s2;
      n += static_cast<long>(want.size());
    }
  r.rms_mm = n ? std::sqrt(sum / static_cast<double>(n)) * 1e3 : 0;
  return r;
}

struct Settings {
  Grid reference{15, 22}, refined{19, 28};
  int steps = 12;  ///< poses a pass: the corner moves 1.9 W / 11 ≈ 26 mm a pose
  std::vector<Grid> geometric{{10, 10}, {16, 24}, {26, 26}, {51, 51}, {100, 100}};
  /// Over 26 a side the mass-spring models solve at 26 and resample, so a
  /// 100 x 100 row is the 26 x 26 row's error at the same cost plus the
  /// resampling: not run again.
  std::vector<Grid> springs{{10, 10}, {16, 24}, {26, 26}};
  /// Solved on the whole grid, no physics-grid cap (none: not run; 51 x 51
  /// takes seconds a pose on the three models).
  Grid whole_physics{0, 0};
  std::vector<Grid> shell{{10, 10}, {16, 24}};
  std::vector<cache::Lattice> lattices{{12, 4}, {24, 6}, {48, 12}};
  Grid served{37, 54};
  bool survey = true;
  /// fem-shell's tolerance for the reference, and the tighter one its check
  /// runs at (its default, 1e-4, leaves poses along a drag that move by
  /// millimetres at 1e-5).
  double reference_tolerance = 1e-5, tight_tolerance = 3e-6;
  bool two_drags = false;  ///< only the lifted bottom corner and the top corner
};

}  // namespace

int main(int argc, char** argv) {
  Settings set;
  std::string csv;
  std::string mode = "full";
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--quick") {
        mode = "quick";
        set.reference = {11, 16};
        set.refined = {13, 19};
        set.steps = 12;
        set.whole_physics = {0, 0};
        set.geometric = {{10, 10}, {16, 24}, {51, 51}, {100, 100}};
        set.springs = {{10, 10}, {16, 24}};
        set.shell = {{10, 10}};
        set.lattices = {{12, 4}, {24, 6}};
        set.survey = false;
      } else if (a == "--tiny") {
        mode = "tiny";
        set.reference = {8, 12};
        set.refined = {10, 15};
        set.steps = 8;
        set.two_drags = true;
        set.geometric = {{10, 10}};
        set.springs = {{6, 8}};
        set.shell = {{4, 6}};
        set.lattices = {{6, 3}};
        set.served = {12, 18};
        set.whole_physics = {0, 0};
        set.survey = false;
      } else if (a == "--csv" && i + 1 < argc) {
        csv = argv[++i];
      } else {
        fail_input("usage: turn_error [--quick|--tiny] [--csv FILE]");
      }
    }
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "turn_error: %s\n", e.what());
    return 2;
  }

  ModelOptions base;  // the default page and stock: 0.15 x 0.22 m, office80
  const std::vector<Drag> all = drags(base.sheet, set.steps, set.two_drags);
  auto options_at = [&](Grid g) {
    ModelOptions o = base;
    o.grid = g;
    return o;
  };
  auto maker = [](std::string model, ModelOptions o) {
    return [model, o] { return make_model(model, o); };
  };
  std::fprintf(stderr, "turn_error (%s): reference fem-shell %dx%d, %zu drags of %zu poses\n",
               mode.c_str(), set.reference.nx, set.reference.ny, all.size(),
               all[0].pointers.size());
  auto reference_options = [&](Grid g, double tolerance) {
    ModelOptions o = options_at(g);
    o.tolerance = tolerance;
    return o;
  };
  const Posed ref =
      pose_all(maker("fem-shell", reference_options(set.reference, set.reference_tolerance)), all);
  std::fprintf(stderr, "  reference: median %.3g s a pose, %d of %zu failed\n",
               percentile(ref.cpu_seconds, 0.5), ref.failed, ref.cpu_seconds.size());

  auto grid_name = [](Grid g) { return to_string(g); };
  // The reference against itself: one more refinement and a tighter tolerance.
  const Posed refined =
      pose_all(maker("fem-shell", reference_options(set.refined, set.reference_tolerance)), all);
  const Posed tight =
      pose_all(maker("fem-shell", reference_options(set.reference, set.tight_tolerance)), all);
  // A pose is settled where the refined reference is within kSettledShare of
  // W of it everywhere: elsewhere the meshes snap between branches at
  // different moments of the drag, and no model can be judged against either.
  constexpr double kSettledShare = 0.02;
  Settled settled(all.size());
  int unsettled = 0, judged = 0;
  {
    GridResampler onto(refined.grid, ref.grid, true);
    std::vector<Vec3> r;
    for (std::size_t d = 0; d < all.size(); ++d) {
      settled[d].assign(all[d].pointers.size(), false);
      for (std::size_t k = static_cast<std::size_t>(all[d].lead); k < all[d].pointers.size(); ++k) {
        const auto& a = ref.poses[d][k];
        const auto& b = refined.poses[d][k];
        if (a.empty() || b.empty()) continue;
        onto.resample(b, r);
        double worst = 0;
        for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, norm(a[i] - r[i]));
        settled[d][k] = worst <= kSettledShare * base.sheet.width;
        ++judged;
        if (!settled[d][k]) ++unsettled;
      }
    }
  }
  std::fprintf(stderr, "  reference settled on %d of %d poses\n", judged - unsettled, judged);

  std::vector<Row> rows;
  auto add = [&](const std::string& family, const std::string& model, const std::string& config,
                 const Posed& posed) {
    rows.push_back(compare(family, model, config, posed, ref, all, settled));
    const Row& r = rows.back();
    std::fprintf(stderr, "  %-16s %-28s median %9.1f us  rms %8.3f mm  max %8.3f mm\n",
                 model.c_str(), config.c_str(), r.median_us, r.rms_mm, r.max_mm);
  };
  char tolerance_name[64];
  std::snprintf(tolerance_name, sizeof tolerance_name, "tolerance %g ", set.tight_tolerance);
  // Over every pose (what the settled set leaves out), then the settled ones.
  rows.push_back(compare("reference", "fem-shell",
                         "refined " + grid_name(set.refined) + ", every pose", refined, ref, all));
  rows.push_back(compare("reference", "fem-shell",
                         tolerance_name + grid_name(set.reference) + ", every pose", tight, ref,
                         all));
  add("reference", "fem-shell", "refined " + grid_name(set.refined), refined);
  add("reference", "fem-shell", tolerance_name + grid_name(set.reference), tight);
  for (const char* model : {"peel2d", "peel3d", "cylinder", "cone"})
    for (Grid g : set.geometric) {
      add("geometric", model, grid_name(g),
          pose_all(maker(model, options_at(g)), all, nullptr, true));
      if (std::string(model) == "peel2d") break;  // no grid: one row
    }
  for (const char* model : {"spring-basic", "spring-bend", "spring-dihedral"}) {
    for (Grid g : set.springs)
      add("mass-spring", model, grid_name(g), pose_all(maker(model, options_at(g)), all));
    // The whole grid solved, no physics-grid cap (the default solves over 26 at 26).
    if (set.whole_physics.nx > 0) {
      ModelOptions o = options_at(set.whole_physics);
      o.physics_grid = set.whole_physics;
      add("mass-spring", model,
          grid_name(set.whole_physics) + " physics " + grid_name(set.whole_physics),
          pose_all(maker(model, o), all));
    }
  }
  if (set.survey) {
    // The survey's own integrators, on the smallest grid and one drag (the
    // bottom corner lifted): a pose takes them seconds.
    const std::vector<Drag> one{all[1]};
    Posed ref_one = ref;
    ref_one.poses = {ref.poses[1]};
    const Settled settled_one{settled[1]};
    ModelOptions o = options_at({10, 10});
    o.solver = "survey";
    o.max_iterations = 2000;  // time steps a pose; past it the pose counts as failed
    for (const char* model : {"spring-dihedral", "fem-shell"}) {
      rows.push_back(compare(std::string(model) == "fem-shell" ? "fem-shell" : "mass-spring", model,
                             "10x10 --solver survey, one drag", pose_all(maker(model, o), one),
                             ref_one, one, settled_one));
      std::fprintf(stderr, "  %-16s %-28s median %9.1f us  rms %8.3f mm\n", model,
                   "10x10 --solver survey", rows.back().median_us, rows.back().rms_mm);
    }
  }
  for (Grid g : set.shell)
    add("fem-shell", "fem-shell", grid_name(g), pose_all(maker("fem-shell", options_at(g)), all));

  // The served path: spring-dihedral's table at the demo's grid (9 x 13) and
  // each lattice density, served at the viewer's grid, f32 and q16.
  const ModelOptions table_options = options_at({9, 13});
  for (const cache::Lattice& l : set.lattices) {
    const cache::Lattice lattice = with_default_band("spring-dihedral", l);
    const cache::CacheKey key = precompute_key("spring-dihedral", table_options, lattice);
    const auto bytes =
        std::make_shared<std::vector<std::uint8_t>>(compute_cache_file(key, 2, true));
    const auto dir = std::filesystem::temp_directory_path() /
                     ("pageturn-turn-error-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / cache::file_name(key);
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes->data()),
               static_cast<std::streamsize>(bytes->size()));
    auto table = server::CacheTable::open(path);
    std::filesystem::remove_all(dir);
    const std::string name = "table 9x13, lattice " + std::to_string(l.along) + "x" +
                             std::to_string(l.across) + ", served " + grid_name(set.served);
    auto served = [table, &set] {
      return std::unique_ptr<PageModel>(new server::CachedModel(table, set.served));
    };
    add("served", "spring-dihedral", name + " f32", pose_all(served, all, nullptr, true));
    std::vector<std::uint8_t> frame;
    add("served", "spring-dihedral", name + " q16",
        pose_all(
            served, all,
            [&frame](Pose& pose) {
              // Through the wire's q16 encoding and back, as the viewer gets it.
              if (protocol::encode_frame(pose, 1, protocol::Encoding::q16, frame,
                                         {.allow_profile = false}))
                return;
              const auto decoded = protocol::decode_frame(frame);
              if (const auto* f = std::get_if<protocol::DecodedFrame>(&decoded))
                pose.vertices = f->grid_vertices(0.22);
            },
            true));
  }

  const double w_mm = base.sheet.width * 1e3;
  // The CSV (to stdout without --csv); scripts/bench_report.py makes the
  // report's tables and plots from it.
  {
    std::ofstream file;
    if (!csv.empty()) file.open(csv);
    std::ostream& f = csv.empty() ? std::cout : file;
    f << "family,model,configuration,poses,failed,compared,other_branch,cpu_median_us,cpu_p95_us,"
         "rms_mm,max_mm,all_max_mm,max_percent_w,flat,reference_unsettled,reference_judged\n";
    for (const Row& r : rows)
      f << r.family << ',' << r.model << ",\"" << r.config << "\"," << r.poses << ',' << r.failed
        << ',' << r.compared << ',' << r.other_branch << ',' << r.median_us << ',' << r.p95_us
        << ',' << r.rms_mm << ',' << r.max_mm << ',' << r.all_max_mm << ',' << 100 * r.max_mm / w_mm
        << ',' << (r.flat ? 1 : 0) << ',' << unsettled << ',' << judged << '\n';
    if (!f) {
      std::fprintf(stderr, "turn_error: cannot write %s\n", csv.empty() ? "stdout" : csv.c_str());
      return 1;
    }
  }
  return 0;
}
