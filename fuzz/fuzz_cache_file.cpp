// libFuzzer target: any bytes a file named *.ptcache may hold (damaged,
// truncated, foreign or hostile). The validation must refuse them with
// InvalidInput (CacheFileError) or accept a file whose every pose decodes to
// finite numbers; anything else (a crash, another exception) is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "cache/format.hpp"
#include "models/core/error.hpp"

using namespace pageturn;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const cache::CacheFile file(std::span<const std::uint8_t>(data, size));
    const auto& key = file.key();
    for (int b = 0; b < key.lattice.across; ++b)
      for (int a = 0; a < key.lattice.along; ++a) {
        const auto pose = file.pose(a, b);
        for (int k = 0; k < key.grid.vertex_count(); ++k) {
          const Vec3 v = pose.vertex(k);
          if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) std::abort();
        }
      }
  } catch (const InvalidInput&) {
    // refused, as a damaged file must be
  }
  return 0;
}
