// Accuracy of serving from the turn cache: the interpolated pose against a direct
// solve at pointer positions between lattice points, as maximum and RMS vertex
// error in millimetres, for several lattice densities, with the memory each costs
// (README, "Turn cache"; the default lattice is chosen from this table).
//
// Test points are the centres of the lattice cells, (a + ½, b + ½) in lattice
// coordinates. The direct solve reaches them the way the precompute reaches the
// lattice points: one fresh model per half-line v = (b + ½)/(B − 1), swept from
// the corner at rest in half steps of φ, so a physical model is warm-started
// along the same kind of path.
//
// usage: cache_accuracy [--models a,b,...] [--grid NXxNY] [--lattices 8x3,16x4,...]
//                       [--threads N]

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "models/error.hpp"
#include "server/cache_store.hpp"
#include "server/cli.hpp"
#include "server/precompute.hpp"

namespace {

using namespace pageturn;
namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

struct Row {
  double max_mm = 0, rms_mm = 0, precompute_s = 0, interp_us = 0;
  int skipped = 0;  ///< test points the direct solve did not converge on
  Vec2 worst_at;  ///< pointer of the largest error
  std::size_t bytes = 0;
  int poses = 0;
};

Row measure(const std::string& model, const ModelOptions& options, cache::Lattice lattice,
            int threads, const fs::path& dir) {
  Row row;
  const cache::CacheKey key = precompute_key(model, options, lattice);
  const auto t0 = std::chrono::steady_clock::now();
  // A lattice point the model cannot reach holds its neighbour's pose (as with
  // precompute --keep-going); the direct solve skips the test points it fails on.
  const auto bytes = compute_cache_file(key, threads, true);
  row.precompute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  row.bytes = bytes.size();
  row.poses = lattice.point_count();
  const fs::path path = dir / cache::file_name(key);
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  const auto table = server::CacheTable::open(path);
  server::CachedModel cached(table);

  double sum2 = 0;
  long count = 0;
  double interp_s = 0;
  long interp_n = 0;
  Pose direct, served;
  const int A = lattice.along, B = lattice.across;
  for (int b = 0; b + 1 < B; ++b) {
    const double v = (b + 0.5) / (B - 1);
    const auto live = make_model(model, options);
    for (int k = 0; k <= 2 * (A - 1); ++k) {
      const double phi = std::numbers::pi * k / (2.0 * (A - 1));
      const Vec2 p = cache::lens_point(options.sheet, lattice, phi, v);
      const Pointer pointer{p.x, p.y, Corner::bottom};
      try {
        live->pose(pointer, direct);
      } catch (const SolveError&) {
        if (k % 2 == 1) ++row.skipped;
        continue;
      }
      if (k % 2 == 0) continue;  // lattice φ: only the cell centres are measured
      const auto s0 = std::chrono::steady_clock::now();
      cached.pose(pointer, served);
      interp_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
      ++interp_n;
      for (std::size_t i = 0; i < direct.vertices.size(); ++i) {
        const double e = norm(direct.vertices[i] - served.vertices[i]) * 1e3;
        if (e > row.max_mm) row.worst_at = p;
        row.max_mm = std::max(row.max_mm, e);
        sum2 += e * e;
        ++count;
      }
    }
  }
  row.rms_mm = count ? std::sqrt(sum2 / count) : 0;
  row.interp_us = interp_n ? interp_s / interp_n * 1e6 : 0;
  fs::remove(path);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    const cli::Args flags(args, {}, {"models", "grid", "lattices", "threads", "paper", "band"});
    std::vector<std::string> models;
    if (auto m = flags.get("models")) {
      models = split(*m, ',');
    } else {
      for (auto name : available_model_names())
        if (!is_live_model(name)) models.emplace_back(name);
      if (models.empty()) models = {"peel3d", "cone"};  // stand-ins before the physical models
    }
    ModelOptions options;
    if (auto g = flags.get("grid")) options.grid = cli::parse_grid(*g);
    if (auto p = flags.get("paper")) options.paper = *p;
    std::vector<cache::Lattice> lattices;
    for (const auto& l : split(flags.get("lattices").value_or("8x3,16x4,24x6,32x8,48x12,64x16"), ',')) {
      const auto x = l.find('x');
      if (x == std::string::npos) fail_input("--lattices: expected AxB,AxB,...");
      lattices.push_back({cli::parse_int("--lattices", l.substr(0, x), 2, 1024),
                          cli::parse_int("--lattices", l.substr(x + 1), 2, 256)});
    }
    const int threads = flags.get("threads") ? cli::parse_int("--threads", *flags.get("threads"), 1, 256) : 0;
    const fs::path dir = fs::temp_directory_path() / ("pageturn-cache-accuracy-" + std::to_string(::getpid()));
    fs::create_directories(dir);

    std::printf("Turn-cache accuracy: interpolated vs direct solve at the lattice cells' centres\n");
    std::printf("page %gx%g m, grid %dx%d, paper %s; q16 poses; interpolation bilinear in (phi, v)\n\n",
                options.sheet.width, options.sheet.height, options.grid.nx, options.grid.ny,
                options.paper.c_str());
    std::printf("| model | lattice | poses | file KiB | max error mm | RMS error mm | precompute s | serve us/pose | worst at (x, y) | unsolved |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& model : models) {
      for (auto lattice : lattices) {
        lattice = with_default_band(model, lattice);
        if (auto b = flags.get("band")) lattice = with_band(lattice, *b);
        const Row r = measure(model, options, lattice, threads, dir);
        std::printf("| %s | %dx%d band %g,%g | %d | %.0f | %.3f | %.3f | %.2f | %.2f | (%.3f, %.3f) | %d |\n",
                    model.c_str(), lattice.along, lattice.across, lattice.below, lattice.above, r.poses, r.bytes / 1024.0,
                    r.max_mm, r.rms_mm, r.precompute_s, r.interp_us, r.worst_at.x, r.worst_at.y,
                    r.skipped);
        std::fflush(stdout);
      }
    }
    fs::remove_all(dir);
    std::printf("\nDESIGN.md: q16 quantization alone is <= 1.7 um on a 0.22 m page; the cache must be\n"
                "served at the cost of an interpolation (the live cone at 16x24: see bench_geometric).\n");
    return 0;
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "cache_accuracy: %s\n", e.what());
    return 2;
  }
}
