// The server's turn-cache store: tables read into memory, interpolation,
// mirroring, refusal of damaged and stale files, many concurrent readers.

#include "cache/store.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "cache/precompute.hpp"
#include "models/core/pose_check.hpp"
#include "models/registry.hpp"
#include "tests/temp_dir.hpp"

namespace pageturn::server {
namespace {

namespace fs = std::filesystem;

/// A scratch directory for one test (tests/temp_dir.hpp).
struct TempDir : test::TempDir {
  TempDir() : test::TempDir("pageturn-cache-store") {}
};

void write_bytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

ModelOptions options(Grid grid = {8, 10}) {
  ModelOptions o;
  o.grid = grid;
  return o;
}

/// Writes the cache for (model, options, lattice) into @p dir; returns its key.
cache::CacheKey write_cache(const fs::path& dir, std::string_view model, const ModelOptions& o,
                            cache::Lattice lattice) {
  const cache::CacheKey key = precompute_key(model, o, lattice);
  write_bytes(dir / cache::file_name(key), compute_cache_file(key, 2));
  return key;
}

/// The demo's spring-dihedral table (9 x 13 on lattice 24 x 6 over its band),
/// whose neighbouring poses differ in shape where the page curls and flops:
/// computed once for the tests that serve it. @p key: its key.
const fs::path& dihedral_demo_table(cache::CacheKey& key) {
  static const TempDir dir;
  static const cache::CacheKey k = write_cache(dir.path(), "spring-dihedral", options({9, 13}),
                                               with_default_band("spring-dihedral", {24, 6}));
  key = k;
  return dir.path();
}

double max_error(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, norm(a[i] - b[i]));
  return e;
}

/// Vertex distances between the lattice poses of @p a scaled by @p scale
/// and those of @p b, as shares of @p b's page width, one per lattice point.
std::vector<double> node_differences(const CacheTable& a, const CacheTable& b, double scale) {
  std::vector<double> out;
  const cache::Lattice& l = b.key().lattice;
  for (int ib = 0; ib < l.across; ++ib)
    for (int ia = 0; ia < l.along; ++ia) {
      double e = 0;
      for (int k = 0; k < b.key().grid.vertex_count(); ++k)
        e = std::max(
            e, norm(scale * a.file().pose(ia, ib).vertex(k) - b.file().pose(ia, ib).vertex(k)));
      out.push_back(e / b.key().sheet.width);
    }
  return out;
}

/// Largest vertex distance between two models' frames over pointers spread
/// across the lens of @p o's page (the lattice's nodes and the middles of its
/// cells), bottom and top corner, as a share of the page's width.
double served_difference(PageModel& a, PageModel& b, const ModelOptions& o,
                         const cache::Lattice& lattice) {
  double worst = 0;
  Pose pa, pb;
  for (int ia = 0; ia < 2 * lattice.along - 1; ++ia)
    for (int ib = 0; ib < 2 * lattice.across - 1; ++ib) {
      const double phi = std::numbers::pi * ia / (2.0 * (lattice.along - 1));
      const Vec2 p = cache::lens_point(o.sheet, lattice, phi, ib / (2.0 * (lattice.across - 1)));
      for (Corner corner : {Corner::bottom, Corner::top}) {
        a.pose({p.x, corner == Corner::bottom ? p.y : o.sheet.height - p.y, corner}, pa);
        b.pose({p.x, corner == Corner::bottom ? p.y : o.sheet.height - p.y, corner}, pb);
        worst = std::max(worst, max_error(pa.vertices, pb.vertices));
      }
    }
  return worst / o.sheet.width;
}

TEST(CacheStore, ASimilarPagesTableServesItScaled) {
  // A page twice the demo's on a paper of the same density, stiffness and
  // caliper-to-width: every dimensionless number of its static equilibrium is
  // the demo page's (H/W, the gravity number qW³/D, the membrane ratio
  // EtW²/D, ν). The demo page's table, scaled by 2, serves it; the big page's
  // own table, computed the same way, is the reference.
  const cache::Lattice lattice = with_default_band("spring-dihedral", {8, 3});
  TempDir small_dir, big_dir, stiff_dir;
  const ModelOptions small = options({9, 13});
  write_cache(small_dir.path(), "spring-dihedral", small, lattice);
  ModelOptions big = small;
  big.sheet = {0.30, 0.44};
  big.paper = paper_stock("grammage=80,thickness=200,E=3.5").name;
  EXPECT_NEAR(gravity_number(big.sheet, paper_stock(big.paper)),
              gravity_number(small.sheet, paper_stock(small.paper)), 1e-9);
  write_cache(big_dir.path(), "spring-dihedral", big, lattice);
  const CacheStore small_store(small_dir.path()), big_store(big_dir.path());

  auto scaled = small_store.make_model("spring-dihedral", big);
  ASSERT_NE(scaled, nullptr);
  EXPECT_DOUBLE_EQ(dynamic_cast<const CachedModel&>(*scaled).scale(), 2);
  EXPECT_EQ(scaled->options().paper, big.paper);
  EXPECT_DOUBLE_EQ(scaled->options().sheet.width, 0.30);
  auto own = big_store.make_model("spring-dihedral", big);
  ASSERT_NE(own, nullptr);
  EXPECT_EQ(dynamic_cast<const CachedModel&>(*own).scale(), 1);
  // The two tables are one table scaled, to rounding, at every lattice point
  // but where rounding alone picks the branch (a pose near a flop): at most
  // one of the 24 (the solves themselves agree to 1e-12 mm).
  const auto nodes = node_differences(*small_store.tables()[0], *big_store.tables()[0], 2);
  EXPECT_LE(std::count_if(nodes.begin(), nodes.end(), [](double e) { return e > 1e-9; }), 1);
  const double served = served_difference(*scaled, *own, big, lattice);
  std::printf(
      "similar page: %zu of %zu lattice poses equal to 1e-9 W; served frames at most "
      "%.3g%% of W apart\n",
      static_cast<std::size_t>(
          std::count_if(nodes.begin(), nodes.end(), [](double e) { return e <= 1e-9; })),
      nodes.size(), served * 100);
  EXPECT_LT(served, 0.02);  // that one pose, blended into its cells' frames

  // The same gravity number on office paper's caliper with E 8 times office
  // paper's: the membrane ratio is 4 times the demo page's, and the page's
  // own table is far enough from the scaled one that similarity keeps the
  // membrane ratio in its key: the demo table does not serve it.
  ModelOptions stiff = big;
  stiff.paper = paper_stock("grammage=80,thickness=100,E=28").name;
  EXPECT_NEAR(gravity_number(stiff.sheet, paper_stock(stiff.paper)),
              gravity_number(small.sheet, paper_stock(small.paper)), 1e-9);
  write_cache(stiff_dir.path(), "spring-dihedral", stiff, lattice);
  const CacheStore stiff_store(stiff_dir.path());
  const auto stiff_nodes = node_differences(*small_store.tables()[0], *stiff_store.tables()[0], 2);
  const double stiff_worst = *std::max_element(stiff_nodes.begin(), stiff_nodes.end());
  std::printf("membrane ratio x4: lattice poses up to %.3g%% of W from the scaled table\n",
              stiff_worst * 100);
  EXPECT_GT(stiff_worst, 0.01);
  EXPECT_EQ(small_store.make_model("spring-dihedral", stiff), nullptr);

  // Not similar: the big page on office paper (γ 8 times the demo's), a page
  // of other proportions, another model.
  ModelOptions office = big;
  office.paper = "office80";
  EXPECT_EQ(small_store.make_model("spring-dihedral", office), nullptr);
  ModelOptions taller = big;
  taller.sheet.height = 0.4401;
  EXPECT_EQ(small_store.make_model("spring-dihedral", taller), nullptr);
  EXPECT_EQ(small_store.make_model("spring-basic", big), nullptr);
  EXPECT_EQ(similar_scale(big_store.tables()[0]->key(), "spring-dihedral", small), 0.5);
}

TEST(CacheStore, ServesAValidFileAndAnswersLatticePointsExactly) {
  TempDir dir;
  const auto key = write_cache(dir.path(), "peel3d", options(), {12, 5});
  std::vector<std::string> log;
  const CacheStore store(dir.path(), [&](const std::string& line) { log.push_back(line); });
  ASSERT_EQ(store.tables().size(), 1u);
  EXPECT_TRUE(store.refused().empty());
  EXPECT_EQ(store.models(), std::vector<std::string>{"peel3d"});
  auto model = store.make_model("peel3d", options());
  ASSERT_TRUE(model);
  EXPECT_EQ(model->name(), "peel3d");
  const auto& table = dynamic_cast<const CachedModel&>(*model).table();
  EXPECT_EQ(table.key(), key);
  Pose pose;
  for (int a = 0; a < key.lattice.along; ++a)
    for (int b = 0; b < key.lattice.across; ++b) {
      const Vec2 p = cache::lattice_point(key.sheet, key.lattice, a, b);
      model->pose({p.x, p.y, Corner::bottom}, pose);
      EXPECT_LT(max_error(pose.vertices, table.file().vertices(a, b)), 1e-8) << a << " " << b;
    }
}

TEST(CacheStore, EveryServedFrameKeepsTheModelsStrainBound) {
  // The demo's lattice of spring-dihedral, whose neighbouring poses differ in
  // shape where the page curls and flops: blending them shortens the sheet
  // by up to 60%. Served over the whole band, every frame keeps the strain
  // bound at the table's grid (a blend that does not is given back its
  // lengths, or else served as the nearest lattice pose) and no resampled
  // frame stretches past it (where the cubic would, the polyline is served).
  cache::CacheKey key;
  const CacheStore store(dihedral_demo_table(key));
  PoseBounds bounds = pose_bounds(paper_stock(key.paper), true, false);
  bounds.resolved_spacing = std::max(key.sheet.width / 8, key.sheet.height / 12);
  long mended = 0, nearest = 0, linear = 0;
  for (const Grid g : {Grid{9, 13}, Grid{20, 30}}) {
    auto model = store.make_model("spring-dihedral", options(g));
    ASSERT_TRUE(model);
    const auto& cached = dynamic_cast<const CachedModel&>(*model);
    Pose pose;
    for (int a = 0; a < 20; ++a)
      for (int b = 0; b < 8; ++b) {
        const Vec2 p =
            cache::lens_point(key.sheet, key.lattice, M_PI * (a + 0.5) / 20, (b + 0.5) / 8);
        model->pose({p.x, p.y, Corner::bottom}, pose);
        const PoseCheck c = check_strain(pose.vertices, g, key.sheet, bounds, g.nx - 1);
        if (g == key.grid)
          EXPECT_TRUE(c.ok()) << c.failure << " at (" << a << ", " << b << ")";
        else
          EXPECT_LE(c.stretch, strain_bound(bounds, g, key.sheet)) << a << " " << b;
      }
    mended += cached.mended_frames();
    nearest += cached.nearest_frames();
    linear += cached.linear_frames();
  }
  std::printf(
      "160 frames a grid: %ld blends given back their lengths, %ld served as the nearest lattice "
      "pose, %ld resampled linearly\n",
      mended, nearest, linear);
  EXPECT_GT(mended + nearest, 0) << "no blend broke the bound: the test no longer exercises it";
}

TEST(CacheStore, ADragAcrossTheBandMovesNoVertexFarBetweenTwoFrames) {
  // spring-dihedral's demo lattice, whose neighbouring poses differ by up to
  // 76 mm at a vertex where the curl moves along the turn: a blend there is
  // given back its lattice poses' lengths instead of snapping to the nearest
  // pose, so a reader's drag (8 sweeps across the band, a target step of
  // about 0.1% of the page's width) moves no vertex by more than 15 mm from
  // one frame to the next. Snapping (Mend::none) moves one by 76 mm.
  const ModelOptions o = options({9, 13});
  cache::CacheKey key;
  const CacheStore store(dihedral_demo_table(key));
  auto worst_move = [&](CachedModel::Mend mend) {
    auto model = store.make_model("spring-dihedral", o);
    auto& cached = dynamic_cast<CachedModel&>(*model);
    cached.set_mend(mend);
    double worst = 0;
    for (int b = 0; b < 8; ++b) {
      Pose last, pose;
      for (int a = 0; a <= 400; ++a) {
        const Vec2 p = cache::lens_point(key.sheet, key.lattice, M_PI * a / 400, (b + 0.5) / 8);
        model->pose({p.x, p.y, Corner::bottom}, pose);
        if (a > 0) worst = std::max(worst, max_error(pose.vertices, last.vertices));
        std::swap(last, pose);
      }
    }
    return worst;
  };
  const double mended = worst_move(CachedModel::Mend::lengths);
  const double snapped = worst_move(CachedModel::Mend::none);
  std::printf("largest vertex move between two frames: %.1f mm mended, %.1f mm snapped\n",
              1000 * mended, 1000 * snapped);
  EXPECT_LT(mended, 0.015);
  EXPECT_GT(snapped, 0.015) << "the lattice no longer snaps: the test no longer exercises the mend";
}

TEST(CacheStore, APointerBeyondTheBandIsServedTheBandsEdge) {
  // A table on a band (a physical model's default): a pointer between the band's
  // upper edge and the lens' upper arc gets the pose at the edge, with the target
  // saying where the corner went, never an extrapolation.
  TempDir dir;
  const auto key = write_cache(dir.path(), "cone", options(), {12, 5, 0.1, 0.5});
  const CacheStore store(dir.path());
  auto model = store.make_model("cone", options());
  ASSERT_TRUE(model);
  Pose beyond, edge;
  int checked = 0;
  for (int a = 1; a + 1 < key.lattice.along; ++a) {
    const Vec2 top = cache::lattice_point(key.sheet, key.lattice, a, key.lattice.across - 1);
    model->pose({top.x, top.y + 0.02, Corner::bottom}, beyond);
    model->pose({top.x, top.y, Corner::bottom}, edge);
    EXPECT_LT(max_error(beyond.vertices, edge.vertices), 1e-12) << a;
    EXPECT_LT(
        max_error(edge.vertices, store.tables()[0]->file().vertices(a, key.lattice.across - 1)),
        1e-8);
    EXPECT_LT(norm(beyond.target.position - edge.target.position), 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, key.lattice.along - 2);
}

TEST(CacheStore, PoseHasTheLiveModelsTargetProgressAndMirror) {
  TempDir dir;
  write_cache(dir.path(), "cone", options(), {24, 6});
  const CacheStore store(dir.path());
  auto cached = store.make_model("cone", options());
  ASSERT_TRUE(cached);
  auto live = make_model("cone", options());
  const Sheet sheet;
  Pose c, l, top;
  for (Vec2 p : {Vec2{0.1, 0.03}, Vec2{-0.05, 0.08}, Vec2{0.3, -0.2}, Vec2{0.0, 0.0}}) {
    cached->pose({p.x, p.y, Corner::bottom}, c);
    live->pose({p.x, p.y, Corner::bottom}, l);
    EXPECT_TRUE(finite(c));
    EXPECT_EQ(c.kind, PoseKind::grid);
    EXPECT_DOUBLE_EQ(c.progress, l.progress);
    // The model's own target (cone moves it to the nearest reachable pose),
    // interpolated like the vertices.
    EXPECT_NEAR(c.target.position.x, l.target.position.x, 0.01);
    EXPECT_NEAR(c.target.position.z, l.target.position.z, 0.01);
    // The top corner is the bottom table mirrored: row j of the top pose is row
    // ny−1−j of the bottom pose with y ↦ H − y.
    cached->pose({p.x, sheet.height - p.y, Corner::top}, top);
    const int nx = c.grid.nx, ny = c.grid.ny;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3 b = c.vertices[(ny - 1 - j) * nx + i];
        const Vec3 t = top.vertices[j * nx + i];
        EXPECT_NEAR(t.x, b.x, 1e-12);
        EXPECT_NEAR(t.y, sheet.height - b.y, 1e-12);
        EXPECT_NEAR(t.z, b.z, 1e-12);
      }
    // The spine column stays on the Y axis (as in every model).
    for (int j = 0; j < ny; ++j) EXPECT_NEAR(c.vertices[j * nx].x, 0.0, 1e-5);
  }
}

TEST(CacheStore, InterpolationConvergesWithTheLatticeDensity) {
  // Between lattice points the interpolated pose approaches the direct solve as
  // the lattice gets denser: the RMS vertex error falls (bench/cache_accuracy
  // prints the full table, max and RMS, for every model).
  double previous = HUGE_VAL;
  for (cache::Lattice lattice :
       {cache::Lattice{8, 3}, cache::Lattice{16, 5}, cache::Lattice{48, 12}}) {
    TempDir dir;
    write_cache(dir.path(), "cone", options(), lattice);
    const CacheStore store(dir.path());
    auto cached = store.make_model("cone", options());
    auto live = make_model("cone", options());
    const Sheet sheet;
    double sum2 = 0;
    int n = 0;
    Pose c, l;
    for (int k = 0; k < 40; ++k) {
      // The same test points for every density (lens coordinates of a fixed lattice).
      const Vec2 p = cache::lens_point(sheet, {8, 5}, 0.3 + 0.06 * k, 0.1 + 0.02 * k);
      cached->pose({p.x, p.y, Corner::bottom}, c);
      live->pose({p.x, p.y, Corner::bottom}, l);
      for (std::size_t i = 0; i < c.vertices.size(); ++i, ++n) {
        const double e = norm(c.vertices[i] - l.vertices[i]);
        sum2 += e * e;
      }
    }
    const double rms = std::sqrt(sum2 / n);
    EXPECT_LT(rms, previous) << lattice.along << "x" << lattice.across;
    previous = rms;
  }
  EXPECT_LT(previous, 0.003);  // 3 mm RMS at 48x12
}

TEST(CacheStore, RefusesDamagedAndForeignFilesAndServesTheRest) {
  TempDir dir;
  const auto key = write_cache(dir.path(), "cone", options(), {10, 4});
  const auto good = compute_cache_file(key, 1);
  auto truncated = good;
  truncated.resize(good.size() / 2);
  auto flipped = good;
  flipped[good.size() - 100] ^= 0x10;
  write_bytes(dir.path() / "a_truncated.ptcache", truncated);
  write_bytes(dir.path() / "b_flipped.ptcache", flipped);
  write_bytes(dir.path() / "c_empty.ptcache", {});
  write_bytes(dir.path() / "d_text.ptcache", {'h', 'e', 'l', 'l', 'o'});
  // A valid file made by another pageturn version: stale.
  auto stale_key = key;
  stale_key.version = "0.0.1";
  stale_key.lattice = {12, 4};
  write_bytes(dir.path() / cache::file_name(stale_key), compute_cache_file(stale_key, 1));
  write_bytes(dir.path() / "ignored.txt", {'x'});  // not a cache file name: not looked at
  std::vector<std::string> log;
  const CacheStore store(dir.path(), [&](const std::string& line) { log.push_back(line); });
  ASSERT_EQ(store.tables().size(), 1u);
  EXPECT_EQ(store.tables()[0]->key(), key);
  ASSERT_EQ(store.refused().size(), 5u);
  auto reason_of = [&](const std::string& name) {
    for (const auto& r : store.refused())
      if (r.path.filename() == name) return r.reason;
    return std::string("(not refused)");
  };
  EXPECT_NE(reason_of("a_truncated.ptcache").find("truncated"), std::string::npos);
  EXPECT_NE(reason_of("b_flipped.ptcache").find("checksum"), std::string::npos);
  EXPECT_NE(reason_of("c_empty.ptcache").find("empty"), std::string::npos);
  EXPECT_NE(reason_of("d_text.ptcache").find("not a pageturn cache"), std::string::npos);
  EXPECT_NE(reason_of(cache::file_name(stale_key)).find("pageturn version is 0.0.1"),
            std::string::npos)
      << reason_of(cache::file_name(stale_key));
  // Every refusal is logged with the file's path.
  for (const auto& r : store.refused()) {
    bool named = false;
    for (const auto& line : log)
      named |= line.find(r.path.string()) != std::string::npos &&
               line.find("refusing") != std::string::npos;
    EXPECT_TRUE(named) << r.path;
  }
  // The valid file is still served.
  EXPECT_TRUE(store.make_model("cone", options()));
}

TEST(CacheStore, AServedFileTruncatedInPlaceAndAFifoHarmNothing) {
  // The server serves a copy: a table truncated in place while it runs (cp or
  // rsync --inplace over it) is still served whole, never a SIGBUS; a FIFO
  // named like a table is refused at once instead of hanging the start.
  TempDir dir;
  const auto key = write_cache(dir.path(), "cone", options(), {10, 4});
  ASSERT_EQ(::mkfifo((dir.path() / "f_fifo.ptcache").c_str(), 0644), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const CacheStore store(dir.path());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  ASSERT_EQ(store.tables().size(), 1u);
  ASSERT_EQ(store.refused().size(), 1u);
  EXPECT_NE(store.refused()[0].reason.find("not a regular file"), std::string::npos)
      << store.refused()[0].reason;
  auto model = store.make_model("cone", options());
  ASSERT_TRUE(model);
  const fs::path table = dir.path() / cache::file_name(key);
  ::truncate(table.c_str(), 64);
  Pose pose;
  for (int a = 0; a < 20; ++a) {
    const Vec2 p = cache::lens_point(key.sheet, key.lattice, M_PI * (a + 0.5) / 20, 0.5);
    model->pose({p.x, p.y, Corner::bottom}, pose);
    for (const Vec3& v : pose.vertices) ASSERT_TRUE(finite(v));
  }
}

TEST(CacheStore, NotCachedGivesTheCommandThatFillsIt) {
  TempDir dir;
  write_cache(dir.path(), "cone", options(), {10, 4});
  const CacheStore store(dir.path());
  EXPECT_FALSE(store.find("cone", options({16, 24})));
  EXPECT_FALSE(store.find("peel3d", options()));
  ModelOptions o = options();
  o.paper = "survey";
  EXPECT_FALSE(store.find("cone", o));
  o = options();
  o.support = Support::none;
  EXPECT_FALSE(store.find("cone", o));
  const std::string cmd = store.precompute_command("fem-shell", options({16, 24}));
  EXPECT_EQ(cmd,
            "pageturn precompute --model fem-shell --page 0.15x0.22 --grid 16x24 --paper "
            "office80 --lattice " +
                std::to_string(kDefaultLattice.along) + "x" +
                std::to_string(kDefaultLattice.across) + " --cache-dir " + dir.path().string());
  // A missing directory is an empty store, not an error.
  const CacheStore none(dir.path() / "missing");
  EXPECT_TRUE(none.tables().empty());
}

TEST(CacheStore, AnotherGridIsTheTableResampled) {
  // The viewer asks for the grid that fits the window; a table of another grid
  // for the same settings serves it, resampled in material coordinates by the
  // cubic of models/core/resample.hpp.
  TempDir dir;
  write_cache(dir.path(), "cone", options({8, 10}), {10, 4});
  const CacheStore store(dir.path());
  EXPECT_FALSE(store.find("cone", options({15, 19})));  // no exact table
  auto same = store.make_model("cone", options({8, 10}));
  auto fine = store.make_model("cone", options({15, 19}));
  ASSERT_TRUE(same && fine);
  EXPECT_FALSE(store.make_model("cone", [] {
    auto o = options({15, 19});
    o.paper = "survey";
    return o;
  }()));
  Pose a, b;
  for (const Pointer& p :
       {Pointer{0.11, 0.02, Corner::bottom}, Pointer{-0.03, 0.05, Corner::top}}) {
    same->pose(p, a);
    fine->pose(p, b);
    ASSERT_EQ(b.grid.nx, 15);
    ASSERT_EQ(b.vertices.size(), 15u * 19u);
    double worst_node = 0, worst_mid = 0, worst_linear = 0;
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 8; ++i) {
        // (2i, 2j) of the fine grid is (i, j) of the table; between two table
        // vertices inside a row, the Catmull-Rom midpoint (−P₋₁ + 9P₀ + 9P₁ − P₂)/16.
        worst_node =
            std::max(worst_node, norm(b.vertices[2 * j * 15 + 2 * i] - a.vertices[j * 8 + i]));
        if (i >= 1 && i < 6) {
          const Vec3* r = &a.vertices[j * 8];
          const Vec3 mid = (1.0 / 16) * (9.0 * (r[i] + r[i + 1]) - (r[i - 1] + r[i + 2]));
          worst_mid = std::max(worst_mid, norm(b.vertices[2 * j * 15 + 2 * i + 1] - mid));
          worst_linear = std::max(
              worst_linear, norm(b.vertices[2 * j * 15 + 2 * i + 1] - 0.5 * (r[i] + r[i + 1])));
        }
      }
    EXPECT_LT(worst_node, 1e-12);
    EXPECT_LT(worst_mid, 1e-12);
    EXPECT_GT(worst_linear, 1e-6);  // not the chord: the cone's rows are curved
    for (const auto& v : b.vertices) EXPECT_GE(v.z, 0.0);  // the stack
  }
}

TEST(CacheStore, PrefersTheDensestLattice) {
  TempDir dir;
  write_cache(dir.path(), "cone", options(), {10, 4});
  write_cache(dir.path(), "cone", options(), {20, 6});
  const CacheStore store(dir.path());
  ASSERT_EQ(store.tables().size(), 2u);
  EXPECT_EQ(store.find("cone", options())->key().lattice, (cache::Lattice{20, 6}));
}

TEST(CacheStore, ManyConcurrentReadersOfOneMapping) {
  TempDir dir;
  write_cache(dir.path(), "peel3d", options({12, 16}), {16, 6});
  const auto store = CacheStore::shared(dir.path());
  EXPECT_EQ(store, CacheStore::shared(dir.path()));  // one store per directory
  const Sheet sheet;
  std::vector<Vec2> pointers;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-0.2, 0.2), uy(-0.1, 0.25);
  for (int k = 0; k < 500; ++k) pointers.push_back({ux(rng), uy(rng)});
  // Reference answers from one reader.
  std::vector<std::vector<Vec3>> expected;
  {
    auto model = store->make_model("peel3d", options({12, 16}));
    Pose pose;
    for (Vec2 p : pointers) {
      model->pose({p.x, p.y, Corner::bottom}, pose);
      expected.push_back(pose.vertices);
    }
  }
  constexpr int kReaders = 16;
  std::atomic<int> mismatches{0}, poses{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r)
    readers.emplace_back([&, r] {
      auto model = store->make_model("peel3d", options({12, 16}));  // one per session
      Pose pose;
      for (int round = 0; round < 4; ++round)
        for (std::size_t k = 0; k < pointers.size(); ++k) {
          const std::size_t i = (k * 7 + static_cast<std::size_t>(r) * 31) % pointers.size();
          model->pose({pointers[i].x, pointers[i].y, Corner::bottom}, pose);
          {
            bool same = pose.vertices.size() == expected[i].size();
            for (std::size_t v = 0; same && v < pose.vertices.size(); ++v)
              same = pose.vertices[v].x == expected[i][v].x &&
                     pose.vertices[v].y == expected[i][v].y &&
                     pose.vertices[v].z == expected[i][v].z;
            if (!same) ++mismatches;
          }
          ++poses;
        }
    });
  for (auto& t : readers) t.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_EQ(poses.load(), kReaders * 4 * 500);
}

}  // namespace
}  // namespace pageturn::server
