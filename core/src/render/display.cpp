#include "render/display.h"

#include <cmath>
#include <cstring>
#include <string>

#include "ibl/error.h"

namespace ibl {

double tonemap_value(Tonemap op, double x) {
  if (!(x > 0)) return 0;  // negative and NaN
  switch (op) {
    case Tonemap::kClamp:
      return x < 1 ? x : 1;
    case Tonemap::kReinhard:
      return std::isinf(x) ? 1.0 : x / (1.0 + x);
    case Tonemap::kAces: {
      if (std::isinf(x)) return 1.0;
      const double v = 0.6 * x;
      const double y = v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14);
      return y < 0 ? 0 : (y > 1 ? 1 : y);
    }
  }
  return 0;
}

Rgb tonemap(Tonemap op, const Rgb& c, double exposure_stops) {
  const double k = std::exp2(exposure_stops);
  return Rgb(static_cast<float>(tonemap_value(op, k * c.x)),
             static_cast<float>(tonemap_value(op, k * c.y)),
             static_cast<float>(tonemap_value(op, k * c.z)));
}

std::uint8_t srgb_encode(double x) {
  if (!(x > 0)) return 0;
  if (x >= 1) return 255;
  const double e = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return static_cast<std::uint8_t>(std::lround(e * 255.0));
}

Tonemap parse_tonemap(const char* name) {
  if (std::strcmp(name, "clamp") == 0) return Tonemap::kClamp;
  if (std::strcmp(name, "reinhard") == 0) return Tonemap::kReinhard;
  if (std::strcmp(name, "aces") == 0) return Tonemap::kAces;
  throw Error(ErrorCode::kInvalidArgument,
              std::string("unknown tonemap '") + name + "' (clamp, reinhard, aces)");
}

const char* tonemap_name(Tonemap op) {
  switch (op) {
    case Tonemap::kClamp: return "clamp";
    case Tonemap::kReinhard: return "reinhard";
    case Tonemap::kAces: return "aces";
  }
  return "?";
}

}  // namespace ibl
