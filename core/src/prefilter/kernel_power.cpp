#include "prefilter/kernel_power.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace ibl {

// GCC and Clang compile this function twice, for AVX2 and for the baseline, and pick one
// when the library loads (an ifunc): 2.1 ns a value with AVX2, 7 ns with SSE2.
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("avx2", "default")))
#endif
void fractional_power_in_place(double* t, int count, double f) {
  const float ff = static_cast<float>(f);
  constexpr std::int32_t kTiny = 0x0DA24260;   // bits of 1e-30f
  constexpr std::int32_t kSqrt2 = 0x3FB504F3;  // bits of sqrt(2)
  // Integer operations only where a branch would be: a float compare in a select keeps GCC
  // from if-converting the loop (it may trap), and the loop then is not vectorised.
  for (int i = 0; i < count; ++i) {
    const float x = static_cast<float>(t[i]);
    std::int32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const std::int32_t live = bits > 0;      // x > 0: a negative float's bits are negative
    bits = bits > kTiny ? bits : kTiny;      // x >= 1e-30: a normal float, log2 x >= -100
    std::int32_t e = (bits >> 23) - 127;     // x = m 2^e, m in [1, 2)
    std::int32_t mb = (bits & 0x7fffff) | 0x3f800000;
    const std::int32_t big = mb > kSqrt2;    // m in [sqrt 2, 2): halve it
    mb -= big << 23;
    e += big;
    float m;
    std::memcpy(&m, &mb, sizeof m);
    // ln m = 2 atanh(s) = 2 (s + s^3/3 + s^5/5 + s^7/7 + s^9/9 + ...), s = (m-1)/(m+1), |s| < 0.172
    const float s = (m - 1.0f) / (m + 1.0f);
    const float s2 = s * s;
    const float ln_m = s * (2.0f + s2 * (2.0f / 3 + s2 * (2.0f / 5 + s2 * (2.0f / 7 + s2 * (2.0f / 9)))));
    const float y = ff * (static_cast<float>(e) + ln_m * 1.44269504f);  // f log2 x, in [-100, 0.5]
    const float r = (y + 12582912.0f) - 12582912.0f;                     // nearest integer (1.5 * 2^23)
    const float g = (y - r) * 0.693147181f;                              // |g| <= ln(2) / 2
    const float q =
        1.0f + g * (1.0f + g * (0.5f + g * (1.0f / 6 + g * (1.0f / 24 + g * (1.0f / 120 + g * (1.0f / 720 + g * (1.0f / 5040)))))));
    const std::int32_t k = static_cast<std::int32_t>(r);                 // in [-100, 1]
    const std::int32_t two_k_bits = ((k + 127) << 23) & -live;           // 2^k, or 0 where x <= 0
    float two_k;
    std::memcpy(&two_k, &two_k_bits, sizeof two_k);
    t[i] = static_cast<double>(q * two_k);
  }
}

void kernel_power_in_place(double* t, int count, double n) {
  const double whole = std::floor(n);
  if (!(n >= 0) || whole > 1048576.0) {
    for (int i = 0; i < count; ++i) t[i] = t[i] > 0.0 ? std::pow(t[i], n) : 0.0;
    return;
  }
  thread_local std::vector<double> frac;
  const bool fractional = n != whole;
  if (fractional) {
    frac.assign(t, t + count);
    fractional_power_in_place(frac.data(), count, n - whole);
  }
  unsigned bits = static_cast<unsigned>(whole);
  if (bits != 1) {
    thread_local std::vector<double> base_buf;
    base_buf.assign(t, t + count);
    double* base = base_buf.data();
    // t^0 is 1 in front and 0 behind (Lobe::kernel), as every other power of the clamped t
    for (int i = 0; i < count; ++i) t[i] = t[i] > 0.0 ? 1.0 : 0.0;
    for (; bits != 0; bits >>= 1) {
      if (bits & 1u)
        for (int i = 0; i < count; ++i) t[i] *= base[i];
      if (bits > 1)
        for (int i = 0; i < count; ++i) base[i] *= base[i];
    }
  } else {
    for (int i = 0; i < count; ++i) t[i] = t[i] > 0.0 ? t[i] : 0.0;
  }
  if (fractional)
    for (int i = 0; i < count; ++i) t[i] *= frac[i];
}

}  // namespace ibl
