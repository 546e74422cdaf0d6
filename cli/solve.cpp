#include "cli/solve.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli/args.hpp"
#include "models/core/error.hpp"
#include "models/registry.hpp"
#include "protocol/pose_json.hpp"

namespace pageturn {

int run_solve(const std::vector<std::string>& argv) {
  const cli::Args args(argv, {"free", "progress"},
                       {"model", "page", "grid", "paper", "pointer", "corner", "spine", "support",
                        "format", "out", "solver", "dt", "tol", "max-iterations", "physics-grid"});
  const auto model_name = args.get("model");
  if (!model_name) fail_input("solve needs --model NAME");
  const ModelOptions options = cli::model_options(args);
  const bool free = args.has("free");
  if (free == args.has("pointer"))
    fail_input("solve needs exactly one of --pointer X,Y and --free");
  if (free && args.has("corner")) fail_input("--corner goes with --pointer, not --free");
  const std::string format = args.get("format").value_or("json");
  if (format != "json" && format != "obj")
    fail_input("--format: expected json or obj, got '" + format + "'");

  auto model = make_model(*model_name, options);
  if (args.has("progress"))
    model->set_progress(
        [](const PageModel::Progress& p) {
          char line[200];
          std::snprintf(line, sizeof line,
                        "pageturn solve: step %ld of %ld (%.0f%%), residual %.3g vertex weights, "
                        "speed %.3g m/s\n",
                        p.steps, p.budget, 100.0 * p.steps / p.budget, p.residual, p.speed);
          std::cerr << line << std::flush;
        },
        1.0);
  Pose pose;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (free) {
      model->pose_free(pose);
    } else {
      Pointer p = cli::parse_pointer(*args.get("pointer"));
      if (auto c = args.get("corner")) p.corner = cli::parse_corner(*c);
      model->pose(p, pose);
    }
  } catch (const SolveError& e) {
    // A physical model that diverged or did not come to rest: no pose to write.
    // SolveError's message says which: not converged, or a pose rejected by the
    // check (models/core/pose_check.hpp), with the bound it broke.
    std::cerr << "pageturn solve: no pose: " << e.what() << '\n';
    return 3;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!finite(pose)) {
    std::cerr << "pageturn solve: the model produced a non-finite pose\n";
    return 1;
  }
  const SolveReport report{model->name(), &options, seconds};

  std::ofstream file;
  std::ostream* out = &std::cout;
  if (auto path = args.get("out")) {
    file.open(*path, std::ios::binary | std::ios::trunc);
    if (!file) fail_input("--out: cannot write '" + *path + "'");
    out = &file;
  }
  if (format == "json") {
    *out << pose_to_json(pose, report) << '\n';
  } else {
    write_obj(*out, pose, report);
  }
  out->flush();
  if (!*out) {
    std::cerr << "pageturn solve: writing the output failed\n";
    return 1;
  }
  return 0;
}

}  // namespace pageturn
