#include "ibl/lobe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "ibl/error.h"
#include "ibl/types.h"
#include "prefilter/ggx_kernel.h"
#include "prefilter/kernel_power.h"
#include "prefilter/zonal.h"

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
  return {Kind::kPhong, n, 0.0};
}

Lobe Lobe::ggx(double roughness) {
  if (!(roughness >= kMinGgxRoughness && roughness <= 1.0)) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "GGX roughness must lie in [%g, 1], got %g (a smoother material is a mirror)",
                  kMinGgxRoughness, roughness);
    throw Error(ErrorCode::kInvalidArgument, buf);
  }
  const double a2 = roughness * roughness * roughness * roughness;
  return {Kind::kGgx, 1.0 / a2, roughness};
}

namespace {

// The kernel of a GGX lobe, made once per roughness a thread asks for (its normalisation is
// a closed form, but kernel() is called per texel).
const GgxKernel& ggx_kernel_of(const Lobe& lobe) {
  thread_local double cached_roughness = -1.0;
  thread_local GgxKernel cached(1.0);
  if (cached_roughness != lobe.roughness) {
    cached = GgxKernel(lobe.roughness * lobe.roughness);
    cached_roughness = lobe.roughness;
  }
  return cached;
}

}  // namespace

Lobe Lobe::mirror() { return {Kind::kMirror, std::numeric_limits<double>::infinity()}; }

double Lobe::kernel(double t) const {
  if (kind == Kind::kMirror || t <= 0.0) return 0.0;
  if (kind == Kind::kDiffuse) return t / kPi;
  if (kind == Kind::kGgx) return ggx_kernel_of(*this).at(t);
  return (exponent + 1.0) / kTwoPi * std::pow(t, exponent);
}

void Lobe::shape_in_place(double* t, int count) const {
  switch (kind) {
    case Kind::kMirror:
      for (int i = 0; i < count; ++i) t[i] = 0.0;
      return;
    case Kind::kDiffuse:
      for (int i = 0; i < count; ++i) t[i] = t[i] > 0.0 ? t[i] : 0.0;
      return;
    case Kind::kPhong:
      kernel_power_in_place(t, count, exponent);
      return;
    case Kind::kGgx: {
      // t (alpha^2 / q)^2 with q = alpha^2 + (1 - alpha^2)(1 - t)/2: a rational function,
      // cheaper than the pow of a fractional Phong exponent.
      const double a2 = roughness * roughness * roughness * roughness;
      const double b = 0.5 * (1.0 - a2);
      for (int i = 0; i < count; ++i) {
        const double c = t[i] > 0.0 ? t[i] : 0.0;
        const double r = a2 / (a2 + b * (1.0 - c));
        t[i] = c * r * r;
      }
      return;
    }
  }
}

std::vector<double> Lobe::band_factors(int max_band) const {
  if (kind == Kind::kMirror) return std::vector<double>(static_cast<std::size_t>(std::max(0, max_band)) + 1, 1.0);
  if (kind == Kind::kGgx) return ggx_kernel_of(*this).factors(max_band);
  return phong_factors(exponent, max_band);
}

int Lobe::band_limit(double threshold, int search_to) const {
  if (kind == Kind::kGgx) return ggx_kernel_of(*this).band_limit(threshold, search_to);
  return phong_band_limit(exponent, threshold);
}

double Lobe::support_one_minus_cos(double fraction) const {
  if (kind == Kind::kMirror) return 0.0;
  if (fraction <= 0.0) return 1.0;  // the whole hemisphere
  if (kind == Kind::kGgx) return ggx_kernel_of(*this).support_one_minus_cos(fraction);
  // 1 - fraction^(1/(n+1)) with expm1 for precision when n is large.
  return -std::expm1(std::log(fraction) / (exponent + 1.0));
}

double Lobe::weight_outside(double one_minus_cos) const {
  if (kind == Kind::kMirror || one_minus_cos >= 1.0) return 0.0;
  if (!(one_minus_cos > 0.0)) return 1.0;
  if (kind == Kind::kGgx) return ggx_kernel_of(*this).outside(one_minus_cos);
  return std::exp((exponent + 1.0) * std::log1p(-one_minus_cos));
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

namespace {

// The shortest "%g" decimal of v with at least min_digits significant digits that reads back
// exactly.
std::string shortest_decimal(double v, int min_digits) {
  char buf[64];
  for (int digits = min_digits; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace

std::string Lobe::name() const {
  switch (kind) {
    case Kind::kDiffuse: return "diffuse";
    case Kind::kMirror: return "mirror";
    case Kind::kGgx: return "ggx_" + shortest_decimal(roughness, 6);
    case Kind::kPhong: break;
  }
  // The shortest decimal that reads back as the exponent, with at least as many significant
  // digits as its integer part has, so that "%g" never switches to "1e+06" for a large
  // exponent (1000000 and 1000001 once shared the name "phong_1e+06").
  const int integer_digits = exponent >= 1.0 ? static_cast<int>(std::floor(std::log10(exponent))) + 1 : 1;
  return "phong_" + shortest_decimal(exponent, std::max(6, integer_digits));
}

}  // namespace ibl
