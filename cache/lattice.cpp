#include "cache/lattice.hpp"
#include "models/registry.hpp"

#ifndef PAGETURN_VERSION
#define PAGETURN_VERSION "unknown"
#endif

namespace pageturn {

namespace fs = std::filesystem;

cache::Lattice with_default_band(std::string_view model, cache::Lattice lattice) {
  const bool physical = !is_live_model(model);
  lattice.below = physical ? cache::kPhysicalBandBelow : 1.0;
  lattice.above = physical ? cache::kPhysicalBandAbove : 1.0;
  return lattice;
}

std::string_view pageturn_version() { return PAGETURN_VERSION; }

std::string precompute_command(std::string_view model, const ModelOptions& o,
                               const cache::Lattice& lattice, const fs::path& cache_dir) {
  std::string cmd = "pageturn precompute --model " + std::string(model) + " --page " +
                    cache::format_number(o.sheet.width) + "x" +
                    cache::format_number(o.sheet.height) + " --grid " + std::to_string(o.grid.nx) +
                    "x" + std::to_string(o.grid.ny) + " --paper " + o.paper;
  if (o.spine != Spine::hinged) cmd += " --spine clamped";
  if (o.support != Support::stack) cmd += " --support none";
  if (o.solver != ModelOptions{}.solver) cmd += " --solver " + o.solver;
  if (o.time_step != 0) cmd += " --dt " + cache::format_number(o.time_step);
  if (o.tolerance != 0) cmd += " --tol " + cache::format_number(o.tolerance);
  if (o.max_iterations != 0) cmd += " --max-iterations " + std::to_string(o.max_iterations);
  cmd += " --lattice " + std::to_string(lattice.along) + "x" + std::to_string(lattice.across);
  const cache::Lattice usual = with_default_band(model, lattice);
  if (lattice.below != usual.below || lattice.above != usual.above)
    cmd += " --band " + cache::format_number(lattice.below) + "," +
           cache::format_number(lattice.above);
  cmd += " --cache-dir " + (cache_dir.empty() ? std::string("DIR") : cache_dir.string());
  return cmd;
}

}  // namespace pageturn
