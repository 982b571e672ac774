#include "ibl/map_storage.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace ibl {

int storage_mantissa_bits(double tolerance) {
  if (!(tolerance > 0)) return 23;
  for (int b = 10; b < 23; ++b) {
    if (std::ldexp(1.0, -(b + 1)) <= tolerance / 64.0) return b;
  }
  return 23;
}

double storage_rounding(int bits) {
  return bits >= 23 ? 0.0 : std::ldexp(1.0, -(std::max(bits, 0) + 1));
}

void round_mantissa(EnvMap& map, int bits) {
  if (bits >= 23) return;
  bits = std::max(bits, 0);
  // IEEE 754 binary32: adding half of the dropped part's weight to the bit pattern and
  // clearing the dropped bits rounds the magnitude to nearest (a carry into the exponent is
  // the next binade's correct value). The sign bit is untouched.
  const int drop = 23 - bits;
  const std::uint32_t half = std::uint32_t{1} << (drop - 1);
  const std::uint32_t keep = ~((std::uint32_t{1} << drop) - 1);
  float* p = map.data();
  const std::size_t n = 3 * map.texel_count();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t u;
    std::memcpy(&u, &p[i], sizeof u);
    if ((u & 0x7f800000u) == 0x7f800000u) continue;  // Inf and NaN: left for the writer to refuse
    std::uint32_t r = (u + half) & keep;
    if ((r & 0x7f800000u) == 0x7f800000u) r = u & keep;  // would overflow to Inf
    std::memcpy(&p[i], &r, sizeof r);
  }
}

}  // namespace ibl
