#pragma once
/// @file `pageturn solve`: pose one sheet and write it as JSON or OBJ.

#include <string>
#include <vector>

namespace pageturn {

/// Runs `pageturn solve` with the arguments after the subcommand; returns the
/// process exit code (0 ok, 2 bad input). Errors go to stderr.
int run_solve(const std::vector<std::string>& args);

}  // namespace pageturn
