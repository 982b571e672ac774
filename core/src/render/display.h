// From linear radiance to a picture: exposure, a tonemap, and the sRGB transfer function.
#pragma once

#include <cstdint>

#include "ibl/scene.h"
#include "ibl/types.h"

namespace ibl {

// The tonemap of one linear value (after exposure), into [0, 1]:
//   kClamp     min(x, 1)
//   kReinhard  x / (1 + x) per channel (Reinhard et al. 2002, eq. 3)
//   kAces      Narkowicz 2015's rational fit of the ACES filmic curve,
//              f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) of 0.6 x, clamped
// Negative and NaN inputs give 0.
double tonemap_value(Tonemap op, double x);
Rgb tonemap(Tonemap op, const Rgb& linear, double exposure_stops);

// The sRGB encoding of IEC 61966-2-1: 12.92 x below 0.0031308, else 1.055 x^(1/2.4) - 0.055,
// rounded to 8 bits. x is clamped to [0, 1].
std::uint8_t srgb_encode(double x);

Tonemap parse_tonemap(const char* name);  // "clamp", "reinhard", "aces"; throws Error
const char* tonemap_name(Tonemap op);

}  // namespace ibl
