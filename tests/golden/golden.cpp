/// @file The golden poses: a fixed set of poses of every model, recorded once
/// and compared on every run, so that a change meant to keep behaviour (a
/// restructuring, a moved expression) is proven to keep it.
///
///   test_golden                       compares with tests/data/golden/poses.txt
///   test_golden --record FILE         writes the current poses to FILE
///
/// A pose matches when its kind, its iteration count and its number of points
/// are the same and every coordinate is within 1e-12 m of the recorded one; the
/// test also reports how many poses are bit-identical. A cache table matches
/// when its bytes hash the same (a table is written by the same arithmetic as
/// the poses, so a moved expression shows in the poses first).
#include <gtest/gtest.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cache/precompute.hpp"
#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"

namespace pageturn {
namespace {

/// One recorded result: a pose's numbers, a thrown error's message, or a cache
/// table's size and hash.
struct Record {
  std::string kind;  ///< "grid", "polygons", "error" or "bytes"
  int iterations = 0;
  std::vector<double> values;  ///< grid: x y z per vertex; polygons: x y z u v per point
  std::string text;            ///< error message, or the table's "size hash"
};

using Records = std::map<std::string, Record>;

Record record_of(const Pose& pose) {
  Record r;
  r.iterations = pose.iterations;
  if (pose.kind == PoseKind::grid) {
    r.kind = "grid";
    for (const auto& v : pose.vertices) r.values.insert(r.values.end(), {v.x, v.y, v.z});
  } else {
    r.kind = "polygons";
    for (const auto& poly : pose.polygons) {
      r.values.push_back(static_cast<double>(poly.side));
      for (std::size_t k = 0; k < poly.points.size(); ++k) {
        const auto& p = poly.points[k];
        const auto& t = poly.uv[k];
        r.values.insert(r.values.end(), {p.x, p.y, p.z, t.x, t.y});
      }
    }
  }
  r.values.insert(r.values.end(),
                  {pose.target.position.x, pose.target.position.y, pose.target.position.z,
                   pose.progress, pose.rows_identical ? 1.0 : 0.0});
  if (pose.crease.present) {
    r.values.insert(r.values.end(),
                    {pose.crease.from.x, pose.crease.from.y, pose.crease.to.x, pose.crease.to.y});
  }
  return r;
}

/// Runs @p f and records its pose, or the error it threw.
Record attempt(const std::function<void(Pose&)>& f) {
  Pose pose;
  try {
    f(pose);
  } catch (const std::exception& e) {
    Record r;
    r.kind = "error";
    r.text = e.what();
    return r;
  }
  return record_of(pose);
}

std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (auto b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

/// A reader's drag of the bottom corner across the turn on the default page
/// (0.15 × 0.22 m): lifted, over the spine, nearly turned.
const std::vector<Pointer> kDrag{{0.14, 0.005, Corner::bottom},  {0.11, 0.02, Corner::bottom},
                                 {0.075, 0.035, Corner::bottom}, {0.03, 0.04, Corner::bottom},
                                 {-0.02, 0.035, Corner::bottom}, {-0.07, 0.02, Corner::bottom},
                                 {-0.13, 0.005, Corner::bottom}};

std::string case_name(std::string_view model, const Grid& g, std::string_view what, int k) {
  return std::string(model) + " " + to_string(g) + " " + std::string(what) + " " +
         std::to_string(k);
}

void drag(Records& out, std::string_view model, ModelOptions o, std::string_view what,
          const std::vector<Pointer>& pointers) {
  auto m = make_model(model, o);
  for (std::size_t k = 0; k < pointers.size(); ++k) {
    out[case_name(model, o.grid, what, static_cast<int>(k))] =
        attempt([&](Pose& p) { m->pose(pointers[k], p); });
  }
}

Records compute() {
  Records out;
  for (const ModelInfo& info : model_registry()) {
    const std::string_view model = info.name;
    for (const Grid g : {Grid{10, 10}, Grid{16, 24}}) {
      ModelOptions o;
      o.grid = g;
      drag(out, model, o, "drag", kDrag);
      // The top corner, from rest: the mirrored frame of every model.
      drag(out, model, o, "top", {{0.13, 0.21, Corner::top}});
    }
    // The free cantilever: clamped at the spine, no support, its own weight.
    ModelOptions o;
    o.grid = Grid{10, 10};
    o.spine = Spine::clamped;
    o.support = Support::none;
    auto m = make_model(model, o);
    out[case_name(model, o.grid, "cantilever", 0)] = attempt([&](Pose& p) { m->pose_free(p); });
    // The free page on the stack, hinged (the physical models' default start).
    o.spine = Spine::hinged;
    o.support = Support::stack;
    auto h = make_model(model, o);
    out[case_name(model, o.grid, "free", 0)] = attempt([&](Pose& p) { h->pose_free(p); });
    if (info.physical()) {
      // The survey's own integrator, a short drag from rest.
      ModelOptions s;
      s.grid = Grid{6, 6};
      s.solver = "survey";
      drag(out, model, s, "survey", {{0.14, 0.005, Corner::bottom}, {0.135, 0.01, Corner::bottom}});
    }
  }
  // A mass-spring sheet solved on its physics grid and resampled onto a finer one.
  for (auto model : {"spring-dihedral", "spring-bend"}) {
    ModelOptions o;
    o.grid = Grid{32, 30};
    drag(out, model, o, "resampled", {kDrag[0], kDrag[1]});
  }
  // A grid the coarse model serves (at least 2,500 vertices): the first lift
  // through the coarse grid, then a small move from the coarse model's change.
  {
    ModelOptions o;
    o.grid = Grid{50, 50};
    o.physics_grid = o.grid;
    drag(out, "spring-dihedral", o, "fine",
         {{0.13, 0.01, Corner::bottom}, {0.125, 0.012, Corner::bottom}});
  }
  // Cache tables: a geometric and a physical model, small lattices.
  for (auto [model, lattice] : {std::pair{"cylinder", cache::Lattice{6, 3}},
                                std::pair{"spring-dihedral", cache::Lattice{6, 3}},
                                std::pair{"fem-shell", cache::Lattice{4, 3}}}) {
    ModelOptions o;
    o.grid = Grid{9, 13};
    const auto key = precompute_key(model, o, with_default_band(model, lattice));
    const auto bytes = compute_cache_file(key, 2);
    Record r;
    r.kind = "bytes";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%zu %016" PRIx64, bytes.size(), fnv1a(bytes));
    r.text = buf;
    out[std::string(model) + " 9x13 table 0"] = r;
  }
  return out;
}

void write(const Records& records, std::ostream& os) {
  os << "pageturn-golden 1\n";
  char buf[32];
  for (const auto& [name, r] : records) {
    os << "case " << name << "\n"
       << r.kind << " " << r.iterations << " " << r.values.size() << "\n";
    if (r.kind == "error" || r.kind == "bytes") os << r.text << "\n";
    for (double v : r.values) {
      std::snprintf(buf, sizeof buf, "%.17g", v);
      os << buf << "\n";
    }
  }
}

Records read(std::istream& is) {
  Records out;
  std::string line;
  std::getline(is, line);
  if (line != "pageturn-golden 1") return out;
  while (std::getline(is, line)) {
    if (!line.starts_with("case ")) return {};
    Record r;
    std::size_t n = 0;
    std::string header;
    std::getline(is, header);
    std::istringstream hs(header);
    hs >> r.kind >> r.iterations >> n;
    if (r.kind == "error" || r.kind == "bytes") std::getline(is, r.text);
    r.values.resize(n);
    for (auto& v : r.values) {
      std::getline(is, header);
      v = std::strtod(header.c_str(), nullptr);
    }
    out[line.substr(5)] = std::move(r);
  }
  return out;
}

std::string golden_path() {
  const char* root = std::getenv("PAGETURN_SOURCE_DIR");
  return std::string(root ? root : PAGETURN_TEST_SOURCE_DIR) + "/tests/data/golden/poses.txt";
}

TEST(Golden, EveryModelPosesAsRecorded) {
  std::ifstream in(golden_path());
  ASSERT_TRUE(in) << "no golden file at " << golden_path();
  const Records want = read(in);
  ASSERT_GT(want.size(), 100u) << "the golden file did not parse";
  const Records got = compute();
  EXPECT_EQ(got.size(), want.size());
  int identical = 0, within = 0;
  std::string moved;  // the cases within the bound but not bit-identical
  for (const auto& [name, w] : want) {
    SCOPED_TRACE(name);
    const auto it = got.find(name);
    ASSERT_NE(it, got.end()) << "case no longer computed";
    const Record& g = it->second;
    EXPECT_EQ(g.kind, w.kind);
    EXPECT_EQ(g.text, w.text);
    EXPECT_EQ(g.iterations, w.iterations);
    ASSERT_EQ(g.values.size(), w.values.size());
    double worst = 0;
    bool same = true;
    for (std::size_t k = 0; k < w.values.size(); ++k) {
      worst = std::max(worst, std::abs(g.values[k] - w.values[k]));
      same = same && std::memcmp(&g.values[k], &w.values[k], sizeof(double)) == 0;
    }
    EXPECT_LE(worst, 1e-12);
    (same ? identical : within) += 1;
    if (!same) moved += "  " + name + "\n";
  }
  std::printf("golden: %zu cases, %d bit-identical, %d within 1e-12 m\n", want.size(), identical,
              within);
  if (!moved.empty()) std::printf("not bit-identical:\n%s", moved.c_str());
}

}  // namespace
}  // namespace pageturn

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--record") == 0) {
    std::ofstream out(argv[2]);
    pageturn::write(pageturn::compute(), out);
    return out ? 0 : 1;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
