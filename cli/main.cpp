/// pageturn: one program, subcommands serve, solve, precompute
/// (docs/architecture.md, "Command line"). The models it lists come from the
/// registry (models/registry.hpp).

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cache/precompute.hpp"
#include "cli/precompute.hpp"
#include "cli/serve.hpp"
#include "cli/solve.hpp"
#include "models/core/error.hpp"
#include "models/core/sheet.hpp"
#include "models/registry.hpp"

namespace {

constexpr std::string_view kUsage = R"(usage: pageturn <command> [flags]

commands:
  serve   [--port 8080] [--address 127.0.0.1|0.0.0.0] [--web-root web] [--cache-dir DIR]
          [--threads N] [--workers N] [--max-sessions N] [--max-grid N]
          [--max-http-connections N]
          [--idle-timeout SECONDS] [--log-level trace|debug|info|warn|error]
          [--allow-origin ORIGIN,...|*] [--allow-host NAME,...|*]
          [--precompute-workers N]
          --allow-origin: the browser origins (scheme://host[:port]) allowed
          CORS and the WebSocket; default the server's own and loopback
          --allow-host: bound to loopback, the server answers only a
          loopback Host (DNS rebinding) and these names (a proxy's)
          --precompute-workers: threads computing the turn-cache tables of
          pages no table covers, on demand (default half the cores with
          --cache-dir; 0: refuse such a hello with not_cached)
  solve   --model NAME [--page WxH] [--grid NXxNY] [--paper STOCK]
          (--pointer X,Y [--corner bottom|top] | --free)
          [--spine hinged|clamped] [--support stack|none]
          [--format json|obj] [--out FILE]
          [--solver fast|survey] [--dt S] [--tol T] [--max-iterations N]
          [--physics-grid NXxNY] [--progress]
          --progress: a survey integrator's step, residual and speed on
          stderr about once a second;
          page sides in metres, 0.01 to 2; exit status: 0 ok, 2 bad input,
          3 the model did not converge or its pose broke a bound a sheet of
          paper keeps (the message names it)
  precompute --model NAME [--page WxH] [--grid NXxNY] [--paper STOCK]
          [--spine hinged|clamped] [--support stack|none] [--lattice AxB]
          [--band LO,HI] [--threads N] [--keep-going]
          [--solver fast|survey] [--dt S] [--tol T] [--max-iterations N]
          --cache-dir DIR
  models  [--served live|cache]     the model names, one a line
  stocks  [--names]                 the paper stocks: constants, range, note
          (--names: the names, one a line); any --paper takes a stock's
          name or a custom paper grammage=G,thickness=T,E=E[,nu=N]
          (G in g/m2, T in um, E in GPa)
  --help, --version
)";

/// The usage, with the models table from the registry.
std::string usage() {
  std::string out(kUsage);
  out += "\nmodels (--model NAME):\n";
  for (const pageturn::ModelInfo& m : pageturn::model_registry()) {
    std::string line = "  " + std::string(m.name);
    line.resize(std::max<std::size_t>(line.size() + 1, 19), ' ');
    line += m.live() ? "live  " : "cache ";
    line += "survey " + std::string(m.survey);
    if (!m.survey_integrator.empty())
      line += "; --solver survey: " + std::string(m.survey_integrator);
    if (m.physics_side > 0)
      line += "; --physics-grid (default: sides over " + std::to_string(m.physics_side) +
              " solved at " + std::to_string(m.physics_side) + ")";
    out += line + "\n";
  }
  out += "  The geometric (live) models take no paper, spine, support or solver flags.\n";
  return out;
}

/// `pageturn models [--served live|cache]`: the registry's names, one a line
/// (scripts take the list from here instead of writing it again).
int list_models(const std::vector<std::string>& args) {
  std::optional<bool> live;
  if (args.size() == 2 && args[0] == "--served" && (args[1] == "live" || args[1] == "cache")) {
    live = args[1] == "live";
  } else if (!args.empty()) {
    pageturn::fail_input("expected no flag or --served live|cache");
  }
  for (const pageturn::ModelInfo& m : pageturn::model_registry())
    if (!live || m.live() == *live) std::cout << m.name << '\n';
  return 0;
}

/// `pageturn stocks [--names]`: the paper stocks' constants and what paper
/// each stands for, from paper_stocks().
int list_stocks(const std::vector<std::string>& args) {
  const bool names = args.size() == 1 && args[0] == "--names";
  if (!args.empty() && !names) pageturn::fail_input("expected no flag or --names");
  if (!names) {
    std::printf("%-12s %9s %9s %7s %5s %11s %6s  %s\n", "name", "g/m2", "caliper", "E", "nu", "D",
                "kg/m3", "what paper");
  }
  for (const pageturn::PaperStock& s : pageturn::paper_stocks()) {
    if (names) {
      std::printf("%s\n", s.name.c_str());
      continue;
    }
    std::printf("%-12s %9.0f %6.0f um %3.2f GPa %4.2f %7.0f uNm %6.0f  %.*s\n", s.name.c_str(),
                s.grammage * 1e3, s.thickness * 1e6, s.youngs_modulus * 1e-9, s.poisson_ratio,
                s.bending_stiffness() * 1e6, s.density(), static_cast<int>(s.note.size()),
                s.note.data());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> all(argv + 1, argv + argc);
  if (all.empty() || all[0] == "--help" || all[0] == "-h" || all[0] == "help") {
    std::cout << usage();
    return all.empty() ? 2 : 0;
  }
  if (all[0] == "--version") {
    std::cout << "pageturn " << PAGETURN_VERSION << '\n';
    return 0;
  }
  const std::string& command = all[0];
  const std::vector<std::string> rest(all.begin() + 1, all.end());
  if (std::find_if(rest.begin(), rest.end(),
                   [](const std::string& a) { return a == "--help" || a == "-h"; }) != rest.end()) {
    std::cout << usage();
    return 0;
  }
  try {
    if (command == "solve") return pageturn::run_solve(rest);
    if (command == "precompute") return pageturn::run_precompute(rest);
    if (command == "serve") return pageturn::run_serve(rest);
    if (command == "models") return list_models(rest);
    if (command == "stocks") return list_stocks(rest);
    std::cerr << "pageturn: unknown command '" << command << "'\n" << usage();
    return 2;
  } catch (const pageturn::InvalidInput& e) {
    std::cerr << "pageturn " << command << ": " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pageturn " << command << ": internal error: " << e.what() << '\n';
    return 1;
  }
}
