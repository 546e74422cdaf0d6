// What readers are served from the turn cache, checked as a physical model
// checks its own poses (models/core/pose_check.hpp): for every table of a cache
// directory, grabs over the whole band (cell centres of a 10 × 8 arrangement in
// the lattice's lens coordinates, 80 grabs), each served as a session serves it
// (server::CachedModel: bilinear between lattice poses, then resampled onto the
// session's grid), at the table's own grid and at the viewer's grids. Per table
// and grid: the worst stretch and compression beyond curvature (the check's
// measures; compression at the table's grid only: a resampled frame's shortening
// is the table's chords seen finer), the worst raw edge strain |ℓ/ℓ₀ − 1|, the
// frames over 6% raw strain,
// the frames the pose check would refuse (judged at the table's spacing, as a
// resampled model is), and how many frames the server served as the nearest
// lattice pose or resampled linearly because the blend or the cubic broke the
// strain bound (server::CachedModel), and the median time a frame takes to serve.
// Then a reader's drags: 8 sweeps across the band (one per lens height, 400
// grabs each, the corner's target moving about 0.1% of the page's width a
// grab), the largest move of a vertex between two frames in a row and how many
// frames move one more than 10 mm (a frame that snaps to a lattice pose does),
// beside the largest move between two neighbouring lattice poses of the table.
//
// usage: served_strain [--cache-dir DIR] [--grids 37x54,...] [--mend lengths|none]
//   --mend none: a blend that breaks the bound is not given back its lengths
//   (server::CachedModel::Mend), the nearest lattice pose stands in at once.
//   scripts/precompute-demo fills build/cache with the demo's tables first.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cache/format.hpp"
#include "cache/store.hpp"
#include "models/core/error.hpp"
#include "models/core/pose_check.hpp"
#include "models/registry.hpp"

using namespace pageturn;

namespace {

Grid parse_grid(const std::string& s) {
  int nx = 0, ny = 0;
  char x = 0;
  std::istringstream in(s);
  if (!(in >> nx >> x >> ny) || x != 'x') fail_input("--grids: expected NXxNY, got " + s);
  const Grid g{nx, ny};
  validate(g);
  return g;
}

/// The largest |ℓ/ℓ₀ − 1| of a grid edge.
double raw_strain(const std::vector<Vec3>& v, const Grid& g, const Sheet& sheet) {
  const double hx = sheet.width / (g.nx - 1), hy = sheet.height / (g.ny - 1);
  double worst = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      if (i + 1 < g.nx) worst = std::max(worst, std::abs(norm(v[k + 1] - v[k]) / hx - 1));
      if (j + 1 < g.ny) worst = std::max(worst, std::abs(norm(v[k + g.nx] - v[k]) / hy - 1));
    }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "build/cache";
  std::vector<Grid> grids{{37, 54}};
  auto mend = server::CachedModel::Mend::lengths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "served_strain: %s needs a value\n", a.c_str());
      return 2;
    }
    try {
      if (a == "--cache-dir") {
        dir = argv[++i];
      } else if (a == "--mend") {
        const std::string m = argv[++i];
        if (m != "lengths" && m != "none") fail_input("--mend: lengths or none, got " + m);
        mend = m == "none" ? server::CachedModel::Mend::none : server::CachedModel::Mend::lengths;
      } else if (a == "--grids") {
        grids.clear();
        std::stringstream ss(argv[++i]);
        for (std::string g; std::getline(ss, g, ',');) grids.push_back(parse_grid(g));
      } else {
        std::fprintf(stderr, "served_strain: unknown flag %s\n", a.c_str());
        return 2;
      }
    } catch (const InvalidInput& e) {
      std::fprintf(stderr, "served_strain: %s\n", e.what());
      return 2;
    }
  }
  const server::CacheStore store(
      dir, [](const std::string& m) { std::fprintf(stderr, "served_strain: %s\n", m.c_str()); });
  if (store.tables().empty()) {
    std::fprintf(stderr, "served_strain: no table in %s (scripts/precompute-demo fills one)\n",
                 dir.c_str());
    return 1;
  }
  std::printf(
      "| model | table grid | served grid | frames | worst stretch | worst compression beyond "
      "curvature | worst raw edge strain | frames over 6%% raw | frames the check refuses | served "
      "mended / nearest / linear | µs a frame, median | µs a frame, slowest | µs of its checks, "
      "median | the strain "
      "bound (target) | worst vertex move between two frames of a drag, mm; frames over 10 mm "
      "(frames mended / nearest) | worst move between neighbouring lattice poses, mm "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& table : store.tables()) {
    const cache::CacheKey& key = table->key();
    const PoseBounds bounds = server::served_bounds(key);
    std::vector<Grid> served{key.grid};
    served.insert(served.end(), grids.begin(), grids.end());
    for (const Grid& g : served) {
      server::CachedModel model(table, g);
      model.set_mend(mend);
      double stretch = 0, compression = 0, raw = 0;
      int frames = 0, over6 = 0, refused = 0;
      std::vector<double> micros, check_micros;
      const std::vector<Vec3> lattice_pose = table->file().vertices(0, 0);
      for (int a = 0; a < 10; ++a)
        for (int b = 0; b < 8; ++b) {
          const double phi = std::numbers::pi * (a + 0.5) / 10, v = (b + 0.5) / 8;
          const Vec2 p = cache::lens_point(key.sheet, key.lattice, phi, v);
          Pose pose;
          const auto t0 = std::chrono::steady_clock::now();
          model.pose(Pointer{p.x, p.y, Corner::bottom}, pose);
          const auto t1 = std::chrono::steady_clock::now();
          micros.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
          // What CachedModel checks: the blend at the table's grid (a lattice
          // pose stands in for it here) and, resampled, the frame's stretch.
          (void)check_strain(lattice_pose, key.grid, key.sheet, bounds, key.grid.nx - 1);
          if (!(g == key.grid)) (void)max_stretch(pose.vertices, g, key.sheet, g.nx - 1);
          check_micros.push_back(
              std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t1)
                  .count());
          PoseCheck c = check_pose(pose.vertices, g, key.sheet, bounds, g.nx - 1);
          if (!(g == key.grid)) {
            // A resampled frame: stretch judged at its own grid, compression
            // (the table's chords, seen finer) where the table resolves it.
            const double limit = strain_bound(bounds, g, key.sheet);
            c.compression = 0;
            c.failure =
                c.stretch > limit || c.crossings > 0 || c.sharpest_radius < bounds.min_radius
                    ? "refused"
                    : "";
          }
          const double r = raw_strain(pose.vertices, g, key.sheet);
          ++frames;
          stretch = std::max(stretch, c.stretch);
          compression = std::max(compression, c.compression);
          raw = std::max(raw, r);
          over6 += r > 0.06 ? 1 : 0;
          refused += c.ok() ? 0 : 1;
        }
      const auto median = [](std::vector<double>& m) {
        std::nth_element(m.begin(), m.begin() + m.size() / 2, m.end());
        return m[m.size() / 2];
      };
      const long mended = model.mended_frames(), nearest = model.nearest_frames(),
                 linear = model.linear_frames();
      const double slowest = *std::max_element(micros.begin(), micros.end());
      const double mid_micros = median(micros), mid_check = median(check_micros);
      // The drags: one model of its own, so the counts above are the band's.
      server::CachedModel dragged(table, g);
      dragged.set_mend(mend);
      double jump = 0;
      int jumps = 0;  // frames that move a vertex more than kJump
      constexpr int kDragGrabs = 400;
      constexpr double kJump = 0.01;
      for (int b = 0; b < 8; ++b) {
        Pose last, pose;
        for (int a = 0; a <= kDragGrabs; ++a) {
          const double phi = std::numbers::pi * a / kDragGrabs, v = (b + 0.5) / 8;
          const Vec2 p = cache::lens_point(key.sheet, key.lattice, phi, v);
          dragged.pose(Pointer{p.x, p.y, Corner::bottom}, pose);
          double move = 0;
          if (a > 0)
            for (std::size_t k = 0; k < pose.vertices.size(); ++k)
              move = std::max(move, norm(pose.vertices[k] - last.vertices[k]));
          jump = std::max(jump, move);
          jumps += move > kJump ? 1 : 0;
          std::swap(last, pose);
        }
      }
      // The table's own largest move between two lattice poses next to each
      // other along a lattice line (a flop's two sides): no blend is smoother.
      double lattice_jump = 0;
      for (int b = 0; b < key.lattice.across; ++b)
        for (int a = 0; a + 1 < key.lattice.along; ++a) {
          const auto p = table->file().vertices(a, b), q = table->file().vertices(a + 1, b);
          for (std::size_t k = 0; k < p.size(); ++k)
            lattice_jump = std::max(lattice_jump, norm(p[k] - q[k]));
        }
      std::printf(
          "| %s | %s | %s | %d | %.2f%% | %.2f%% | %.2f%% | %d | %d | %ld / %ld / %ld | %.1f | "
          "%.1f | %.1f | %.1f%% | %.1f, %d over %.0f mm (%ld / %ld) | %.1f |\n",
          key.model.c_str(), to_string(key.grid).c_str(), to_string(g).c_str(), frames,
          100 * stretch, 100 * compression, 100 * raw, over6, refused, mended, nearest, linear,
          mid_micros, slowest, mid_check, 100 * strain_bound(bounds, g, key.sheet), 1000 * jump,
          jumps, 1000 * kJump, dragged.mended_frames(), dragged.nearest_frames(),
          1000 * lattice_jump);
    }
  }
  return 0;
}
