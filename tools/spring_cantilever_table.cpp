// The heavy-elastica cantilever table of the mass-spring models, a
// driver outside ctest for the runs too slow for it (spring-basic's explicit
// Euler takes 0.5–2 min per κ at 16×24). For each page width it poses the free
// cantilever (clamped spine, no support, page height 0.22 m) and prints the
// largest |z − z_elastica| along the middle row in % of the page width, as
// test_spring_models does, with the iterations and the CPU time.
// Usage: spring_cantilever_table MODEL [fast|survey] [NXxNY[@PXxPY]] [width...]
// (defaults: fast, 16x24, widths 0.075 0.1 0.15 0.2 0.275, i.e. κ ≈ 1 … 50).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "models/solvers/elastica.hpp"

using namespace pageturn::solvers;

using namespace pageturn;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL [fast|survey] [NXxNY] [width...]\n", argv[0]);
    return 2;
  }
  ModelOptions o;
  o.spine = Spine::clamped;
  o.support = Support::none;
  o.grid = {16, 24};
  o.solver = argc > 2 ? argv[2] : "fast";
  // NXxNY, or NXxNY@PXxPY: solved on PXxPY and resampled (models/core/resample.hpp).
  Grid physics{};
  const int read = argc > 3 ? std::sscanf(argv[3], "%dx%d@%dx%d", &o.grid.nx, &o.grid.ny,
                                          &physics.nx, &physics.ny)
                            : 2;
  if (read != 2 && read != 4) {
    std::fprintf(stderr, "bad grid '%s' (NXxNY or NXxNY@PXxPY)\n", argv[3]);
    return 2;
  }
  if (read == 4) o.physics_grid = physics;
  // Explicit Euler at its automatic step needs up to ~10⁶ steps here.
  if (o.solver == "survey") o.max_iterations = 20'000'000;
  std::vector<double> widths;
  for (int a = 4; a < argc; ++a) widths.push_back(std::atof(argv[a]));
  if (widths.empty()) widths = {0.075, 0.1, 0.15, 0.2, 0.275};
  const PaperStock& stock = paper_stock(o.paper);
  int failures = 0;
  for (double w : widths) {
    o.sheet = {w, 0.22};
    const double kappa = stock.grammage * 9.81 * std::pow(w, 3) / stock.bending_stiffness();
    auto model = make_model(argv[1], o);
    Pose p;
    const std::clock_t c0 = std::clock();
    try {
      model->pose_free(p);
    } catch (const SolveError& e) {
      std::printf("%s %s %dx%d W=%.3f kappa=%.1f: %s\n", argv[1], model->solver().c_str(),
                  o.grid.nx, o.grid.ny, w, kappa, e.what());
      ++failures;
      continue;
    }
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const auto e = heavy_elastica(kappa);
    const int nx = o.grid.nx, j = o.grid.ny / 2;
    double worst = 0;
    for (int i = 0; i < nx; ++i)
      worst =
          std::max(worst, std::abs(p.vertices[j * nx + i].z - w * e.z_at(double(i) / (nx - 1))));
    std::printf(
        "%s %s %dx%d W=%.3f kappa=%.1f: middle-row sag error %.2f%% of W, %d iterations, %.2f s "
        "CPU\n",
        argv[1], model->solver().c_str(), nx, o.grid.ny, w, kappa, 100 * worst / w, p.iterations,
        cpu);
    std::fflush(stdout);
  }
  return failures == 0 ? 0 : 1;
}
