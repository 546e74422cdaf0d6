#pragma once
/// @file Command-line parsing for `pageturn`: every flag is validated and a bad
/// one gives a sentence naming the flag and what it accepts (InvalidInput).

#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "models/core/model.hpp"

namespace pageturn::cli {

/// Flags of one subcommand: `--name value`, `--name=value`, or a bare `--name`
/// for a switch. Each flag may appear once.
class Args {
 public:
  /// @param switches flags that take no value; @param valued flags that take one.
  /// @throws InvalidInput on an unknown flag, a missing value or a repeated flag.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& switches,
       const std::set<std::string>& valued);

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::optional<std::string> get(const std::string& name) const;

 private:
  std::map<std::string, std::string> values_;
};

double parse_double(std::string_view flag, std::string_view text);
int parse_int(std::string_view flag, std::string_view text, int min, int max);
/// "WxH" in metres, e.g. 0.15x0.22, validated as a Sheet.
Sheet parse_page(std::string_view text);
/// "NXxNY", e.g. 16x24, validated as a Grid; errors name @p flag.
Grid parse_grid(std::string_view text, const char* flag = "--grid");
/// "X,Y" in metres; both finite.
Pointer parse_pointer(std::string_view text);
Corner parse_corner(std::string_view text);
Spine parse_spine(std::string_view text);
Support parse_support(std::string_view text);

/// The model options common to solve and precompute (--page, --grid, --paper,
/// --spine, --support, and for the physical models --solver fast|survey, --dt S,
/// --tol T, --max-iterations N), with the defaults README, "Command line" lists.
ModelOptions model_options(const Args& args);

}  // namespace pageturn::cli
