// libFuzzer target: any text a WebSocket client may send. parse_client_message
// must not throw or crash, and what it accepts must serialize again to finite
// JSON that parses to the same kind of message.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <variant>

#include "protocol/messages.hpp"

using namespace pageturn::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const ClientMessage m = parse_client_message(text);  // never throws
  if (const auto* g = std::get_if<Grab>(&m)) {
    if (!std::isfinite(g->x) || !std::isfinite(g->y)) std::abort();  // no NaN past the parser
  } else if (const auto* h = std::get_if<Hello>(&m)) {
    if (!std::isfinite(h->page.width) || !std::isfinite(h->page.height)) std::abort();
    const ClientMessage again = parse_client_message(to_json(*h));
    if (!std::holds_alternative<Hello>(again)) std::abort();
  }
  return 0;
}
