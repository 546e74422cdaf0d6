// The stress harness of the physical models (and peel3d): property-based runs
// over random and adversarial pointers, pages, stocks, grids and solvers, every
// pose checked as the models check it (models/core/pose_check.hpp) and for the
// hard invariants (spine in place, corner on its target, nothing below the
// stack, finite), drags checked for jumps. A model may fail a pose (SolveError:
// exit 3 of `pageturn solve`, a stand-in in a cache table): that is counted and
// its command listed. What fails the run (exit 1) is a pose handed out that
// breaks a bound or an invariant, or an exception other than SolveError.
//
// Usage: pageturn_stress [--seed N] [--cases N] [--seconds S] [--models a,b,...]
//                        [--survey-share F] [--case-seconds S] [--out FILE]
//                        [--band AxB [--grid NXxNY] [--formats a,b] [--stocks a,b]]
// Writes a Markdown table (per model: poses, share converged, rejected by the
// check, not converged, worst stretch and compression of a pose handed out,
// worst jump of a drag) and the failures' commands to --out (default stdout).
// With --band AxB [--grid NXxNY] the cases are instead the band sweep: a cold
// pose at each cell centre of an A × B arrangement of the band the turn cache
// serves, for every model × page format × stock (bible40, office80, card250),
// tallied per model, format and stock (--formats and --stocks choose among
// them). Each case is reproducible: `--seed N
// --case K` (with the same --band) runs case K alone. A drag is
// cut after --case-seconds (default 60; 0: never), counted as cut.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cache/format.hpp"
#include "models/core/error.hpp"
#include "models/core/pose_check.hpp"
#include "models/registry.hpp"

using namespace pageturn;

namespace {

struct Format {
  const char* name;
  Sheet sheet;
};
// Leaves of real books, width from the spine × height: pocket to folio, and a
// landscape album.
const Format kFormats[] = {
    {"default", {0.15, 0.22}}, {"pocket", {0.105, 0.17}}, {"octavo", {0.16, 0.24}},
    {"quarto", {0.24, 0.30}},  {"folio", {0.30, 0.48}},   {"landscape", {0.28, 0.20}},
};
const char* kStocks[] = {"office80", "bible40", "card250", "survey"};

struct Case {
  std::string model;
  ModelOptions o;
  std::string format;
  bool drag = false;
  std::vector<Pointer> pointers;  ///< one (cold) or a drag's sequence
};

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string solve_command(const Case& c, const Pointer& p) {
  std::string s = "pageturn solve --model " + c.model + " --page " + fmt(c.o.sheet.width) + "x" +
                  fmt(c.o.sheet.height) + " --grid " + to_string(c.o.grid) + " --paper " +
                  c.o.paper + " --pointer=" + fmt(p.x) + "," + fmt(p.y) +
                  (p.corner == Corner::top ? " --corner top" : "");
  if (c.o.solver != "fast") s += " --solver " + c.o.solver;
  return s;
}

/// Case @p k of seed @p seed (independent of the other cases: a replay runs it alone).
Case make_case(const std::vector<std::string>& models, unsigned seed, int k, double survey_share) {
  std::mt19937 rng(seed * 1000003u + static_cast<unsigned>(k));
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Case c;
  c.model = models[static_cast<std::size_t>(pick(static_cast<int>(models.size())))];
  const Format& f = kFormats[pick(std::size(kFormats))];
  c.format = f.name;
  c.o.sheet = f.sheet;
  c.o.paper = kStocks[pick(std::size(kStocks))];
  const int g = pick(4);
  c.o.grid = g == 0 ? Grid{26, 26} : g == 1 ? Grid{9, 13} : Grid{16, 24};
  if (model_info(c.model).physical() && uni(0, 1) < survey_share) c.o.solver = "survey";
  const double w = c.o.sheet.width, h = c.o.sheet.height;
  const Corner corner = pick(2) ? Corner::top : Corner::bottom;
  auto in_frame = [&](double x, double y) {
    return Pointer{x, corner == Corner::top ? h - y : y, corner};
  };
  c.drag = pick(2) == 0;
  if (c.drag) {
    // A reader's turn: from the corner across to past the spine, and back part
    // of the way, at a height above the edge; steps of about the lattice's.
    const double y = uni(-0.05, 0.3) * h;
    const int n = 16;
    for (int s = 0; s <= n; ++s) c.pointers.push_back(in_frame(w * (1 - 2.1 * s / n), y));
    for (int s = 1; s <= n / 2; ++s)
      c.pointers.push_back(in_frame(w * (-1.1 + 2.1 * s / n), y + 0.1 * h * s / n));
  } else {
    // Cold: anywhere around the page, a tenth of the time far away or on a
    // boundary of the lens.
    const int kind = pick(10);
    if (kind == 0) {
      c.pointers.push_back(in_frame(uni(-1e6, 1e6), uni(-1e6, 1e6)));
    } else if (kind == 1) {
      const double a = uni(0, 3.14159);
      c.pointers.push_back(in_frame(w * std::cos(a), w * std::sin(a)));
    } else {
      c.pointers.push_back(in_frame(uni(-1.3 * w, 1.3 * w), uni(-0.3 * h, 1.2 * h)));
    }
  }
  return c;
}

/// What the band sweep runs over: models × formats × stocks.
struct BandSweep {
  std::vector<std::string> models;
  std::vector<Format> formats{std::begin(kFormats), std::end(kFormats)};
  std::vector<std::string> stocks{"bible40", "office80", "card250"};
};

/// Case @p k of the band sweep: every model × format × stock of @p sweep × the
/// cell centres of an @p along × @p across arrangement of the band the turn
/// cache serves (cache::kPhysicalBandBelow/Above), a cold pose each, on
/// @p grid. False past the last case.
bool band_case(const BandSweep& sweep, int k, int along, int across, Grid grid, Case& c) {
  const int per_sheet = along * across;
  const int formats = static_cast<int>(sweep.formats.size());
  const int stocks = static_cast<int>(sweep.stocks.size());
  if (k >= static_cast<int>(sweep.models.size()) * formats * stocks * per_sheet) return false;
  const int point = k % per_sheet, sheet = k / per_sheet;
  const Format& f = sweep.formats[static_cast<std::size_t>(sheet % formats)];
  c = Case{};
  c.model = sweep.models[static_cast<std::size_t>(sheet / (formats * stocks))];
  c.format = f.name;
  c.o.sheet = f.sheet;
  c.o.paper = sweep.stocks[static_cast<std::size_t>((sheet / formats) % stocks)];
  c.o.grid = grid;
  const cache::Lattice band{along, across, cache::kPhysicalBandBelow, cache::kPhysicalBandAbove};
  const int a = point / across, b = point % across;
  const Vec2 p =
      cache::lens_point(f.sheet, band, std::numbers::pi * (a + 0.5) / along, (b + 0.5) / across);
  c.pointers.push_back(Pointer{p.x, p.y, Corner::bottom});
  return true;
}

/// The comma-separated list @p v.
std::vector<std::string> split(const std::string& v) {
  std::vector<std::string> out;
  std::stringstream ss(v);
  for (std::string m; std::getline(ss, m, ',');) out.push_back(m);
  return out;
}

struct Tally {
  int poses = 0, converged = 0, rejected = 0, not_converged = 0;
  int cut = 0;  ///< drags stopped at --case-seconds
  double stretch = 0, compression = 0, jump = 0, seconds = 0, slowest = 0;
  std::vector<std::string> failures;
};

/// The hard invariants of a pose handed out; "" when they hold.
std::string invariants(const Pose& p, const ModelOptions& o, bool physical) {
  if (!finite(p)) return "a non-finite number";
  const Grid& g = o.grid;
  for (int j = 0; j < g.ny; ++j) {
    const Vec3& v = p.vertices[static_cast<std::size_t>(j) * g.nx];
    const double y = o.sheet.height * j / (g.ny - 1);
    if (std::abs(v.x) > 1e-9 || std::abs(v.y - y) > 1e-9 || std::abs(v.z) > 1e-9)
      return "the spine moved at row " + std::to_string(j);
  }
  if (physical && o.support == Support::stack)
    for (const Vec3& v : p.vertices)
      if (v.z < -1e-6 * o.sheet.width) return "a vertex below the stack";
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  unsigned seed = 1;
  int cases = 50, only = -1;
  double seconds = 0, survey_share = 0.1, case_seconds = 60;
  int band_along = 0, band_across = 0;
  Grid band_grid{16, 24};
  std::string out_path;
  BandSweep sweep;
  std::vector<std::string> models{"peel3d", "spring-basic", "spring-bend", "spring-dihedral",
                                  "fem-shell"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "pageturn_stress: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--seed") {
        seed = static_cast<unsigned>(std::stoul(next()));
      } else if (a == "--cases") {
        cases = std::stoi(next());
      } else if (a == "--case") {
        only = std::stoi(next());
      } else if (a == "--seconds") {
        seconds = std::stod(next());
      } else if (a == "--band") {
        const std::string v = next();
        if (std::sscanf(v.c_str(), "%dx%d", &band_along, &band_across) != 2 || band_along < 1 ||
            band_across < 1 || band_along * band_across > 10000)
          throw std::invalid_argument("expected AxB, got " + v);
        // The band's lens coordinates need a lattice the cache accepts.
        cache::validate(cache::Lattice{band_along, band_across, cache::kPhysicalBandBelow,
                                       cache::kPhysicalBandAbove});
      } else if (a == "--grid") {
        const std::string v = next();
        if (std::sscanf(v.c_str(), "%dx%d", &band_grid.nx, &band_grid.ny) != 2)
          throw std::invalid_argument("expected NXxNY, got " + v);
        validate(band_grid);
      } else if (a == "--case-seconds") {
        case_seconds = std::stod(next());
      } else if (a == "--survey-share") {
        survey_share = std::stod(next());
      } else if (a == "--out") {
        out_path = next();
      } else if (a == "--models") {
        models = split(next());
        for (const auto& m : models) (void)model_info(m);
      } else if (a == "--stocks") {
        sweep.stocks = split(next());
        for (const auto& m : sweep.stocks) (void)paper_stock(m);
        if (sweep.stocks.empty()) throw std::invalid_argument("no stock");
      } else if (a == "--formats") {
        sweep.formats.clear();
        for (const auto& name : split(next())) {
          const auto* f = std::find_if(std::begin(kFormats), std::end(kFormats),
                                       [&](const Format& x) { return name == x.name; });
          if (f == std::end(kFormats)) throw std::invalid_argument("no format " + name);
          sweep.formats.push_back(*f);
        }
        if (sweep.formats.empty()) throw std::invalid_argument("no format");
      } else {
        std::fprintf(stderr, "pageturn_stress: unknown flag %s\n", a.c_str());
        return 2;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pageturn_stress: bad value for %s: %s\n", a.c_str(), e.what());
      return 2;
    }
  }

  std::map<std::string, Tally> tally;
  int broken = 0;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  int ran = 0;
  for (int k = only >= 0 ? only : 0;; ++k) {
    if (only >= 0 ? k > only : (seconds > 0 ? elapsed() > seconds : band_along == 0 && k >= cases))
      break;
    Case c;
    if (band_along > 0) {
      sweep.models = models;
      if (!band_case(sweep, k, band_along, band_across, band_grid, c)) break;
    } else {
      c = make_case(models, seed, k, survey_share);
    }
    Tally& t = tally[band_along > 0 ? c.model + " | " + c.format + " | " + c.o.paper : c.model];
    ++ran;
    const bool physical = model_info(c.model).physical();
    PoseBounds bounds = pose_bounds(paper_stock(c.o.paper), c.o.support == Support::stack,
                                    model_info(c.model).free_compression);
    std::unique_ptr<PageModel> m;
    try {
      m = make_model(c.model, c.o);
    } catch (const std::exception& e) {
      std::printf("case %d: %s: cannot make the model: %s\n", k, c.model.c_str(), e.what());
      ++broken;
      continue;
    }
    bounds.resolved_spacing = m->resolved_spacing();  // as the model judges its own poses
    std::fprintf(stderr, "case %d: %s %s %s %s %s %s, %zu poses ...", k, c.model.c_str(),
                 c.format.c_str(), c.o.paper.c_str(), to_string(c.o.grid).c_str(),
                 c.o.solver.c_str(), c.drag ? "drag" : "cold", c.pointers.size());
    Pose p, prev;
    bool have_prev = false;
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t posed = 0;
    for (std::size_t s = 0; s < c.pointers.size(); ++s) {
      if (case_seconds > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
              case_seconds) {
        ++t.cut;
        break;
      }
      ++posed;
      const Pointer& ptr = c.pointers[s];
      ++t.poses;
      const std::string where = c.drag ? "pageturn_stress --seed " + std::to_string(seed) +
                                             " --case " + std::to_string(k) + " (drag, pose " +
                                             std::to_string(s) + ": " + solve_command(c, ptr) + ")"
                                       : solve_command(c, ptr);
      try {
        m->pose(ptr, p);
      } catch (const SolveError& e) {
        const bool rejected = std::string(e.what()).find("pose rejected") != std::string::npos;
        ++(rejected ? t.rejected : t.not_converged);
        if (t.failures.size() < 40)
          t.failures.push_back(std::string(rejected ? "rejected" : "not converged") + " [" +
                               c.format + ", " + c.o.paper + "]: `" + where + "`: " + e.what());
        have_prev = false;
        continue;
      } catch (const std::exception& e) {
        std::printf("case %d: %s threw %s\n", k, where.c_str(), e.what());
        ++broken;
        have_prev = false;
        continue;
      }
      ++t.converged;
      const std::string inv = invariants(p, c.o, physical);
      const int held =
          (p.target.corner == Corner::top ? (c.o.grid.ny - 1) * c.o.grid.nx : 0) + c.o.grid.nx - 1;
      const PoseCheck pc = check_pose(p.vertices, c.o.grid, c.o.sheet, bounds, held);
      if (!inv.empty() || (physical && !pc.ok())) {
        std::printf("BROKEN case %d: %s: %s\n", k, where.c_str(),
                    inv.empty() ? pc.failure.c_str() : inv.c_str());
        ++broken;
      }
      if (physical) {
        t.stretch = std::max(t.stretch, pc.stretch);
        t.compression = std::max(t.compression, pc.compression);
      }
      if (have_prev && c.drag) {
        // The largest move of a vertex between two poses of a drag, in page
        // widths: a reader's step here moves the pointer 0.13 W.
        double jump = 0;
        for (std::size_t v = 0; v < p.vertices.size(); ++v)
          jump = std::max(jump, norm(p.vertices[v] - prev.vertices[v]));
        t.jump = std::max(t.jump, jump / c.o.sheet.width);
      }
      prev = p;
      have_prev = true;
    }
    const double case_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t.seconds += case_s;
    t.slowest = std::max(t.slowest, case_s / static_cast<double>(std::max<std::size_t>(1, posed)));
    // The case's outcome on the progress line, so that a run stopped early
    // still says what it found.
    std::fprintf(stderr, " %.1f s, %d converged, %d rejected, %d not converged so far\n", case_s,
                 t.converged, t.rejected, t.not_converged);
  }

  std::ostringstream md;
  md << "Seed " << seed << ", " << ran << " cases (" << fmt(elapsed()) << " s).\n\n";
  if (band_along > 0)
    md << "Band sweep " << band_along << "x" << band_across << " at " << to_string(band_grid)
       << ", cold poses.\n\n";
  md << (band_along > 0 ? "| model | format | stock " : "| model ")
     << "| poses | converged | rejected by the check | not converged | worst stretch | "
        "worst compression | worst jump (W) | drags cut | s "
        "|\n|---|---|---|---|---|---|---|---|---|---|"
     << (band_along > 0 ? "---|---|\n" : "\n");
  for (const auto& [name, t] : tally) {
    md << "| " << name << " | " << t.poses << " | "
       << fmt(100.0 * t.converged / std::max(1, t.poses)) << "% | " << t.rejected << " | "
       << t.not_converged << " | " << fmt(100 * t.stretch) << "% | " << fmt(100 * t.compression)
       << "% | " << fmt(t.jump) << " | " << t.cut << " | " << fmt(t.seconds) << " |\n";
  }
  md << "\nFailures (up to 40 a model):\n\n";
  for (const auto& [name, t] : tally)
    for (const auto& f : t.failures) md << "- " << f << "\n";
  if (out_path.empty()) {
    std::cout << md.str();
  } else {
    std::ofstream(out_path) << md.str();
    std::cout << md.str().substr(0, md.str().find("\nFailures"));
  }
  if (broken) std::printf("\n%d poses handed out broke a bound or an invariant\n", broken);
  return broken ? 1 : 0;
}
