#include "prefilter/sh.h"

#include <cmath>
#include <cstddef>
#include <string>

#include "ibl/error.h"
#include "prefilter/legendre.h"
#include "prefilter/sh_checks.h"

namespace ibl {

namespace detail {

void check_sh_band(int max_band) {
  if (max_band < 0 || max_band > kShMaxBand) {
    throw Error(ErrorCode::kInvalidArgument, "SH band must lie in [0, " +
                                                 std::to_string(kShMaxBand) + "], got " +
                                                 std::to_string(max_band));
  }
}

void check_sh_coeffs(const ShCoeffs& coeffs) {
  if (coeffs.max_band < 0) throw Error(ErrorCode::kInvalidArgument, "SH coefficients are empty");
  check_sh_band(coeffs.max_band);
  if (coeffs.c.size() != static_cast<std::size_t>(sh_count(coeffs.max_band))) {
    throw Error(ErrorCode::kInvalidArgument,
                "SH coefficients: expected " + std::to_string(sh_count(coeffs.max_band)) +
                    " values for band " + std::to_string(coeffs.max_band) + ", got " +
                    std::to_string(coeffs.c.size()));
  }
}

}  // namespace detail

namespace {

using detail::kSqrt2;
using detail::tri;

std::size_t idx(int l, int m) { return static_cast<std::size_t>(sh_index(l, m)); }

}  // namespace

ShCoeffs::ShCoeffs(int band) : max_band(band) {
  detail::check_sh_band(band);
  c.assign(static_cast<std::size_t>(sh_count(band)), ShRgb(0.0, 0.0, 0.0));
}

void sh_basis(int max_band, const Vec3& dir, double* out) {
  detail::check_sh_band(max_band);
  const double len = dir.length();
  if (!std::isfinite(len) || len == 0.0) {
    throw Error(ErrorCode::kInvalidArgument, "SH basis: direction must be finite and non-zero");
  }
  const Vec3 d = dir / len;
  const double s = std::hypot(d.x, d.y);  // sin θ without cancellation near the poles
  // cos φ, sin φ; at the poles any φ will do since every m > 0 term carries sin^m θ = 0.
  const double cphi = s > 0.0 ? d.x / s : 1.0;
  const double sphi = s > 0.0 ? d.y / s : 0.0;
  const detail::LegendreRecurrence rec(max_band);
  std::vector<double> p(tri(max_band + 1, 0));
  rec.all(d.z, s, p.data());
  // cos mφ, sin mφ by the rotation recurrence (angle addition); error grows like m·ε only.
  double cm = 1.0;
  double sm = 0.0;
  for (int m = 0; m <= max_band; ++m) {
    for (int l = m; l <= max_band; ++l) {
      const double v = p[tri(l, m)];
      if (m == 0) {
        out[idx(l, 0)] = v;
      } else {
        out[idx(l, m)] = kSqrt2 * v * cm;
        out[idx(l, -m)] = kSqrt2 * v * sm;
      }
    }
    const double cn = cm * cphi - sm * sphi;
    sm = sm * cphi + cm * sphi;
    cm = cn;
  }
}

std::vector<double> sh_basis(int max_band, const Vec3& dir) {
  detail::check_sh_band(max_band);
  std::vector<double> out(static_cast<std::size_t>(sh_count(max_band)));
  sh_basis(max_band, dir, out.data());
  return out;
}

std::vector<double> sh_filter_factors(const ShFilter& filter, int max_band) {
  detail::check_sh_band(max_band);
  const auto n = static_cast<std::size_t>(max_band) + 1;
  if (!filter.band_factors.empty() && filter.band_factors.size() < n) {
    throw Error(ErrorCode::kInvalidArgument,
                "SH filter: " + std::to_string(filter.band_factors.size()) +
                    " band factors for band " + std::to_string(max_band));
  }
  if (!std::isfinite(filter.window_width) || filter.window_width < 0.0) {
    throw Error(ErrorCode::kInvalidArgument, "SH filter: window width must be finite and >= 0");
  }
  const double width = filter.window_width > 0.0 ? filter.window_width : max_band + 1.0;
  std::vector<double> f(n);
  for (std::size_t l = 0; l < n; ++l) {
    double v = filter.band_factors.empty() ? 1.0 : filter.band_factors[l];
    const double dl = static_cast<double>(l);
    const double x = kPi * dl / width;
    // Sloan 2008, "Stupid SH Tricks", windowing: σ-factors vanish at and past the width.
    switch (filter.window) {
      case ShWindow::kNone:
        break;
      case ShWindow::kHanning:
        v *= dl < width ? 0.5 * (1.0 + std::cos(x)) : 0.0;
        break;
      case ShWindow::kLanczos:
        v *= dl < width ? detail::sinc(x) : 0.0;
        break;
    }
    f[l] = v;
  }
  return f;
}

ShCoeffs sh_apply(const ShCoeffs& coeffs, const ShFilter& filter) {
  detail::check_sh_coeffs(coeffs);
  const std::vector<double> f = sh_filter_factors(filter, coeffs.max_band);
  ShCoeffs out = coeffs;
  for (int l = 0; l <= coeffs.max_band; ++l) {
    for (int m = -l; m <= l; ++m) out.at(l, m) *= f[static_cast<std::size_t>(l)];
  }
  return out;
}

ShRgb sh_evaluate(const ShCoeffs& coeffs, const Vec3& dir, const ShFilter& filter) {
  detail::check_sh_coeffs(coeffs);
  const std::vector<double> f = sh_filter_factors(filter, coeffs.max_band);
  const std::vector<double> y = sh_basis(coeffs.max_band, dir);
  ShRgb sum(0.0, 0.0, 0.0);
  for (int l = 0; l <= coeffs.max_band; ++l) {
    ShRgb band(0.0, 0.0, 0.0);
    for (int m = -l; m <= l; ++m) band += coeffs.at(l, m) * y[idx(l, m)];
    sum += band * f[static_cast<std::size_t>(l)];
  }
  return sum;
}

}  // namespace ibl
