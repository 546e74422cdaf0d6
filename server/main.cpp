/// pageturn: one program, subcommands serve, solve, precompute (DESIGN.md).

#include <exception>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "models/error.hpp"
#include "server/solve.hpp"

namespace {

constexpr std::string_view kUsage = R"(usage: pageturn <command> [flags]

commands:
  solve   --model NAME [--page WxH] [--grid NXxNY] [--paper STOCK]
          (--pointer X,Y [--corner bottom|top] | --free)
          [--spine hinged|clamped] [--support stack|none]
          [--format json|obj] [--out FILE]
  --help, --version
)";

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> all(argv + 1, argv + argc);
  if (all.empty() || all[0] == "--help" || all[0] == "-h" || all[0] == "help") {
    std::cout << kUsage;
    return all.empty() ? 2 : 0;
  }
  if (all[0] == "--version") {
    std::cout << "pageturn " << PAGETURN_VERSION << '\n';
    return 0;
  }
  const std::string command = all[0];
  const std::vector<std::string> rest(all.begin() + 1, all.end());
  try {
    if (command == "solve") return pageturn::run_solve(rest);
    std::cerr << "pageturn: unknown command '" << command << "'\n" << kUsage;
    return 2;
  } catch (const pageturn::InvalidInput& e) {
    std::cerr << "pageturn " << command << ": " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pageturn " << command << ": internal error: " << e.what() << '\n';
    return 1;
  }
}
