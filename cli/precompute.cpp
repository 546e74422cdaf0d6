#include "cli/precompute.hpp"

#include <unistd.h>

#include <iostream>
#include <string>

#include "cache/lattice.hpp"
#include "cache/precompute.hpp"
#include "cli/args.hpp"
#include "models/core/error.hpp"

namespace pageturn {

cache::Lattice parse_lattice(std::string_view text) {
  const auto x = text.find('x');
  if (x == std::string_view::npos)
    fail_input("--lattice: expected AxB, e.g. 32x8, got '" + std::string(text) + "'");
  cache::Lattice l{cli::parse_int("--lattice", text.substr(0, x), cache::kMinLatticeAlong,
                                  cache::kMaxLatticeAlong),
                   cli::parse_int("--lattice", text.substr(x + 1), cache::kMinLatticeAcross,
                                  cache::kMaxLatticeAcross)};
  cache::validate(l);
  return l;
}

cache::Lattice with_band(cache::Lattice lattice, std::string_view text) {
  const auto comma = text.find(',');
  if (comma == std::string_view::npos)
    fail_input(
        "--band: expected LO,HI (fractions of the lens' lower and upper arcs in (0, 1]), "
        "got '" +
        std::string(text) + "'");
  lattice.below = cli::parse_double("--band", text.substr(0, comma));
  lattice.above = cli::parse_double("--band", text.substr(comma + 1));
  if (!(lattice.below > 0 && lattice.below <= 1 && lattice.above > 0 && lattice.above <= 1))
    fail_input("--band: both fractions must be in (0, 1], got '" + std::string(text) + "'");
  cache::validate(lattice);
  return lattice;
}

int run_precompute(const std::vector<std::string>& argv) {
  const cli::Args args(
      argv, {"keep-going"},
      {"model", "page", "grid", "paper", "spine", "support", "lattice", "band", "threads",
       "cache-dir", "pose-delay-ms", "solver", "dt", "tol", "max-iterations"});
  PrecomputeRequest req;
  const auto model = args.get("model");
  if (!model) fail_input("precompute needs --model NAME");
  req.model = *model;
  req.options = cli::model_options(args);
  if (auto v = args.get("lattice")) req.lattice = parse_lattice(*v);
  req.lattice = with_default_band(req.model, req.lattice);
  if (auto v = args.get("band")) req.lattice = with_band(req.lattice, *v);
  if (auto v = args.get("threads")) req.threads = cli::parse_int("--threads", *v, 1, 256);
  const auto dir = args.get("cache-dir");
  if (!dir || dir->empty()) fail_input("precompute needs --cache-dir DIR");
  req.cache_dir = *dir;
  req.keep_going = args.has("keep-going");
  if (auto v = args.get("pose-delay-ms"))
    req.pose_delay_ms = cli::parse_int("--pose-delay-ms", *v, 0, 60000);
  precompute(req, std::cerr, ::isatty(STDERR_FILENO) != 0);
  return 0;
}

}  // namespace pageturn
