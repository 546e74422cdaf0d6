// How far the turn cache's similarity (cache/store.hpp, similar_scale) is from
// exact, per physical model: a reader's drag posed on the demo page (0.15 x
// 0.22 m, office80, 9 x 13), and the same drag, scaled, posed directly on other
// pages — pages whose dimensionless numbers are all the demo page's (H/W, the
// gravity number γ = qW³/D, the membrane ratio EtW²/D, ν), then pages where one
// of them differs. Each pose is warm-started from the one before, as a reader's
// drag is. Per page: the largest and the RMS distance of a vertex from the demo
// pose scaled, over the drag, in mm and in % of the page's width. A table is
// served scaled only where the first rows say it is exact; the others say why
// the membrane ratio is in the key and what γ's tolerance costs.
//
// usage: similarity [--models spring-basic,spring-dihedral,...] [--steps N]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "cache/store.hpp"
#include "models/core/error.hpp"
#include "models/registry.hpp"

using namespace pageturn;
using server::gravity_number;
using server::membrane_ratio;

namespace {

struct Page {
  const char* what;
  Sheet sheet;
  const char* paper;
};

/// The drag: the bottom corner from the page's outer edge over the spine to
/// the other side, lifted a tenth of the width, in @p steps poses.
std::vector<Pointer> drag(const Sheet& sheet, int steps) {
  std::vector<Pointer> out;
  for (int k = 0; k < steps; ++k) {
    const double s = static_cast<double>(k) / (steps - 1);
    out.push_back({sheet.width * (0.95 - 1.85 * s), 0.1 * sheet.width, Corner::bottom});
  }
  return out;
}

struct Run {
  std::vector<std::vector<Vec3>> poses;
  int failed = 0;
  double seconds = 0;
};

Run pose_drag(const std::string& model, const Page& page, int steps) {
  ModelOptions o;
  o.sheet = page.sheet;
  o.grid = {9, 13};
  o.paper = paper_stock(page.paper).name;
  auto m = make_model(model, o);
  Run r;
  Pose pose;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Pointer& p : drag(page.sheet, steps)) {
    try {
      m->pose(p, pose);
      r.poses.push_back(pose.vertices);
    } catch (const SolveError&) {
      ++r.failed;
      r.poses.emplace_back();
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> models{"spring-basic", "spring-bend", "spring-dihedral", "fem-shell"};
  int steps = 16;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--models" && i + 1 < argc) {
        models.clear();
        std::istringstream in(argv[++i]);
        for (std::string m; std::getline(in, m, ',');) {
          if (!find_model(m) || find_model(m)->live())
            fail_input("--models: not a physical model: " + m);
          models.push_back(m);
        }
      } else if (a == "--steps" && i + 1 < argc) {
        steps = std::atoi(argv[++i]);
        if (steps < 2 || steps > 1000) fail_input("--steps: 2 to 1000");
      } else {
        fail_input("usage: similarity [--models A,B] [--steps N]");
      }
    }
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "similarity: %s\n", e.what());
    return 2;
  }
  const Page base{"the demo page", {0.15, 0.22}, "office80"};
  const Page pages[] = {
      {"2x, all numbers equal", {0.30, 0.44}, "grammage=80,thickness=200,E=3.5"},
      {"0.5x, all numbers equal", {0.075, 0.11}, "grammage=80,thickness=50,E=3.5"},
      {"2x, membrane ratio x4", {0.30, 0.44}, "grammage=80,thickness=100,E=28"},
      {"2x, membrane ratio /4", {0.30, 0.44}, "grammage=80,thickness=400,E=0.4375"},
      {"1x, gamma +0.09% (E 3.497)", {0.15, 0.22}, "grammage=80,thickness=100,E=3.497"},
      // The same paper on a page 2%, 5%, 10% and 20% wider (and as much taller):
      // what serving the nearest node of a family of page sizes, scaled, costs.
      {"1.02x, office80", {0.153, 0.2244}, "office80"},
      {"1.05x, office80", {0.1575, 0.231}, "office80"},
      {"1.1x, office80", {0.165, 0.242}, "office80"},
      {"1.2x, office80", {0.18, 0.264}, "office80"},
  };
  const PaperStock b = paper_stock(base.paper);
  std::printf(
      "drag of %d poses, grid 9x13, warm-started; demo page: gamma %.4g, membrane ratio "
      "%.4g\n\n",
      steps, gravity_number(base.sheet, b), membrane_ratio(base.sheet, b));
  std::printf(
      "| model | page | gamma / demo | membrane ratio / demo | largest | RMS | largest, %% of W | "
      "failed |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const std::string& model : models) {
    const Run ref = pose_drag(model, base, steps);
    for (const Page& page : pages) {
      const PaperStock s = paper_stock(page.paper);
      const double scale = page.sheet.width / base.sheet.width;
      const Run run = pose_drag(model, page, steps);
      double worst = 0, sum = 0;
      long n = 0;
      int failed = ref.failed + run.failed;
      for (int k = 0; k < steps; ++k) {
        const auto& a = ref.poses[static_cast<std::size_t>(k)];
        const auto& c = run.poses[static_cast<std::size_t>(k)];
        if (a.empty() || c.empty()) continue;
        for (std::size_t i = 0; i < a.size(); ++i) {
          const double d = norm(scale * a[i] - c[i]);
          worst = std::max(worst, d);
          sum += d * d;
          ++n;
        }
      }
      std::printf("| %s | %s | %.4f | %.3g | %.3g mm | %.3g mm | %.3g%% | %d |\n", model.c_str(),
                  page.what, gravity_number(page.sheet, s) / gravity_number(base.sheet, b),
                  membrane_ratio(page.sheet, s) / membrane_ratio(base.sheet, b), worst * 1e3,
                  n ? std::sqrt(sum / n) * 1e3 : 0.0, 100 * worst / page.sheet.width, failed);
      std::fflush(stdout);
    }
  }
  return 0;
}
