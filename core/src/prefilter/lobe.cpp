#include "ibl/lobe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "ibl/error.h"
#include "ibl/types.h"

namespace ibl {

Lobe Lobe::phong(double n) {
  if (!(n >= 0.0) || std::isinf(n)) {
    throw Error(ErrorCode::kInvalidArgument,
                "Phong exponent must be a finite number >= 0, got " + std::to_string(n));
  }
  if (n > kMaxPhongExponent) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "Phong exponent %g is above the limit %g: its lobe is narrower than 0.03 degrees, "
                  "finer than any map holds (use the mirror lobe)",
                  n, kMaxPhongExponent);
    throw Error(ErrorCode::kInvalidArgument, buf);
  }
  return {Kind::kPhong, n};
}

Lobe Lobe::mirror() { return {Kind::kMirror, std::numeric_limits<double>::infinity()}; }

double Lobe::kernel(double t) const {
  if (kind == Kind::kMirror || t <= 0.0) return 0.0;
  if (kind == Kind::kDiffuse) return t / kPi;
  return (exponent + 1.0) / kTwoPi * std::pow(t, exponent);
}

double Lobe::support_one_minus_cos(double fraction) const {
  if (kind == Kind::kMirror) return 0.0;
  if (fraction <= 0.0) return 1.0;  // the whole hemisphere
  // 1 - fraction^(1/(n+1)) with expm1 for precision when n is large.
  return -std::expm1(std::log(fraction) / (exponent + 1.0));
}

double Lobe::angular_radius() const {
  if (kind == Kind::kMirror) return 0.0;
  const double mean_one_minus_cos = 1.0 / (exponent + 2.0);
  return std::acos(1.0 - mean_one_minus_cos);
}

std::vector<double> default_phong_exponents() { return {1, 4, 16, 64, 256, 1024, 4096}; }

double phong_exponent_for_roughness(double roughness) {
  const double r = std::clamp(roughness, 0.0, 1.0);
  if (r == 0.0) return std::numeric_limits<double>::infinity();
  return std::max(0.0, (1.0 / (r * r * r * r) - 1.0) / 2.0);
}

double roughness_for_phong_exponent(double n) {
  if (std::isinf(n) && n > 0) return 0.0;
  if (!(n > 0)) return 1.0;
  return std::pow(1.0 / (2.0 * n + 1.0), 0.25);
}

std::string Lobe::name() const {
  switch (kind) {
    case Kind::kDiffuse: return "diffuse";
    case Kind::kMirror: return "mirror";
    case Kind::kPhong: break;
  }
  // The shortest decimal that reads back as the exponent, with at least as many significant
  // digits as its integer part has, so that "%g" never switches to "1e+06" for a large
  // exponent (1000000 and 1000001 once shared the name "phong_1e+06").
  const int integer_digits = exponent >= 1.0 ? static_cast<int>(std::floor(std::log10(exponent))) + 1 : 1;
  char buf[64];
  for (int digits = std::max(6, integer_digits); digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, exponent);
    if (std::strtod(buf, nullptr) == exponent) break;
  }
  return std::string("phong_") + buf;
}

}  // namespace ibl
