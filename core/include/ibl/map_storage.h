// How a prefiltered map's values are stored. A map made to a tolerance of 0.5% of its peak
// carries no information in the low bits of its float mantissas: they are noise, and noise
// does not compress (zip turns a 2048x1024 float map of 25 MB into 22 MB, in 430 ms on two
// cores). Rounding each value to the few mantissa bits the tolerance needs keeps the map as
// float (no range limit, unlike half) and lets EXR's lossless PIZ wavelet coder work: 9.6 MB
// in 85 ms for the same map (docs/storage.md).
#pragma once

#include "ibl/envmap.h"

namespace ibl {

// The fewest float mantissa bits, from 10 (half's) to 23 (all of them), whose rounding error
// is at most 1/64 of `tolerance`: the smallest b with 2^-(b+1) <= tolerance / 64. The default
// tolerance 0.005 gives 13 bits.
int storage_mantissa_bits(double tolerance);

// The largest relative error of a value rounded to the nearest float with `bits` mantissa
// bits: 2^-(bits+1), and 0 for 23 bits (float itself). A lookup is a convex combination of
// texels (bilinear and the pole blend weigh with w >= 0, sum 1), so a map read back from the
// file differs from the map rounded by at most this fraction of its peak luminance.
double storage_rounding(int bits);

// Rounds every value of `map` to the nearest float with `bits` mantissa bits, ties away from
// zero, in place (bits >= 23: unchanged). Idempotent. A value that would round past the
// largest float is truncated instead, so the map stays finite.
void round_mantissa(EnvMap& map, int bits);

}  // namespace ibl
