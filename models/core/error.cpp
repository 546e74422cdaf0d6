#include "models/core/error.hpp"

namespace pageturn {

void fail_input(const std::string& message) { throw InvalidInput(message); }

}  // namespace pageturn
