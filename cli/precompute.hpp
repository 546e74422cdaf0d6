#pragma once
/// @file `pageturn precompute`: the flags, validated, into a precompute run.

#include <string>
#include <string_view>
#include <vector>

#include "cache/format.hpp"

namespace pageturn {

/// Parses --lattice "AxB" (A along the turn, B across it). @throws InvalidInput.
cache::Lattice parse_lattice(std::string_view text);

/// Parses --band "LO,HI" (fractions in (0, 1]) into @p lattice. @throws InvalidInput.
cache::Lattice with_band(cache::Lattice lattice, std::string_view text);

/// `pageturn precompute` with the arguments after the subcommand; returns the
/// exit code (0 ok, 2 bad input, 1 failure).
int run_precompute(const std::vector<std::string>& args);

}  // namespace pageturn
