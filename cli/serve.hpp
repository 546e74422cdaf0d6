#pragma once
/// @file `pageturn serve`: validates the flags and runs the server until SIGINT
/// or SIGTERM.

#include <string>
#include <vector>

#include "server/config.hpp"

namespace pageturn {

/// Runs `pageturn serve` with the arguments after the subcommand; returns the
/// exit code (0 after a graceful shutdown, 2 bad input).
int run_serve(const std::vector<std::string>& args);

namespace server {
/// The flags of serve as a configuration (also sets spdlog's level).
/// @throws InvalidInput naming the bad flag.
ServerConfig parse_serve_args(const std::vector<std::string>& args);
}  // namespace server

}  // namespace pageturn
