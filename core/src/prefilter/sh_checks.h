// The argument checks every SH entry point (prefilter/sh.h) shares, and sinc, which both the
// projection's column integral and the Lanczos window use.
#pragma once

#include <cmath>

#include "prefilter/sh.h"

namespace ibl::detail {

// Throws Error(kInvalidArgument) for a band outside [0, kShMaxBand].
void check_sh_band(int max_band);
// Throws Error(kInvalidArgument) for empty coefficients or a size that does not match the band.
void check_sh_coeffs(const ShCoeffs& coeffs);

inline double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

}  // namespace ibl::detail
