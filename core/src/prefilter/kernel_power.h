// t^n over a buffer, the Phong kernel's power in the accuracy check's exact sums
// (convolve_exact_luminance_at). Every probe evaluates it at each texel of the lobe's
// support, so it sets the check's cost: std::pow takes 11-25 ns a value, and a non-whole
// exponent (6.35, 20.2: the chain's defaults) made the check 5-10x slower than a whole one.
#pragma once

namespace ibl {

// t[i] = max(0, t[i])^n in place, for n >= 0 (t^0: 1 where t > 0, else 0, as Lobe::kernel).
// The whole part of n by repeated squaring in double (exact to rounding, each pass a loop the
// compiler vectorises); a fraction f = n - floor(n) by fractional_power_in_place. Exponents
// above 2^20 fall back to std::pow.
void kernel_power_in_place(double* t, int count, double n);

// t[i] = max(0, t[i])^f in place for 0 <= f < 1 and t <= 1, as 2^(f log2 t) in float
// arithmetic: log2 by the atanh series on the mantissa reduced to [1/sqrt 2, sqrt 2) (5
// terms, remainder below 4e-10), 2^x by a 7th-degree Taylor polynomial on [-1/2, 1/2] (below
// 6e-9), no branches, so it vectorises (AVX2 where the CPU has it). Relative error at most
// 1e-6 + 8e-8 |f log2 t| where t >= 1e-30 (float's rounding of the exponent f log2 t; so
// 2.6e-6 where t^n is 1e-6 of the kernel's peak; kernel_power_test.cpp, against std::pow),
// 0 where t <= 0, and a
// positive t below 1e-30 is taken as 1e-30 (a texel 90 degrees off the lobe's axis to within
// 1e-30 radians, whose power kernel_power_in_place multiplies by t^floor(n) <= 1e-30 unless
// n < 1).
void fractional_power_in_place(double* t, int count, double f);

}  // namespace ibl
