// libFuzzer target: any binary WebSocket message a client (or a broken server)
// may hand the frame decoder. decode_frame must not crash, and a frame it
// accepts holds only finite numbers.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <variant>

#include "protocol/frame.hpp"

using namespace pageturn;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto decoded = protocol::decode_frame(std::span<const std::uint8_t>(data, size));
  if (const auto* f = std::get_if<protocol::DecodedFrame>(&decoded)) {
    for (const Vec3& p : f->points)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
    (void)f->grid_vertices(0.22);
  }
  return 0;
}
