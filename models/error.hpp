#pragma once
/// @file The one exception type for bad input from outside (a flag, a message,
/// a file). Library preconditions that only a bug can break are asserts.

#include <stdexcept>
#include <string>

namespace pageturn {

/// Thrown for any invalid input; what() is a sentence a user can act on.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws InvalidInput with @p message: the single helper used for user errors.
[[noreturn]] void fail_input(const std::string& message);

}  // namespace pageturn
