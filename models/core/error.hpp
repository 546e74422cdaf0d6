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

/// Thrown by a physical model whose solver diverged (non-finite values, energy
/// growth, strain past its bound) or did not come to rest within its iteration
/// budget. The model has already reset itself to its last valid state, so the
/// caller may report the error and keep using it; no pose is handed out.
class SolveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pageturn
