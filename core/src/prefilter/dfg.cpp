#include "ibl/dfg.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "ibl/error.h"
#include "ibl/ggx.h"
#include "ibl/lobe.h"
#include "prefilter/zonal.h"

namespace ibl {

DirectionalAlbedo ggx_directional_albedo(double mu, double roughness, int points) {
  const double m = std::clamp(mu, 1e-4, 1.0);
  const double alpha = ggx_alpha(std::clamp(roughness, kMinGgxRoughness, 1.0));
  const GaussLegendreRule unit = gauss_legendre(points, 0.0, 1.0);
  const double sin_v = std::sqrt(std::max(0.0, 1.0 - m * m));
  // The cuts below move through the azimuths' range [0, pi] as theta_h grows: the horizon cut
  // from cos phi = -1 at theta_h = pi/4 - theta_v/2 to cos phi = 1 at pi/4 + theta_v/2, and
  // the facing cut reaches cos phi = -1 at pi/2 - theta_v. The range in xi is split there
  // (xi = tan^2 / (alpha^2 + tan^2)), so each panel's integrand is smooth inside.
  const double theta_v = std::acos(m);
  std::vector<double> cuts{0.0, 1.0};
  for (double th : {0.25 * kPi - 0.5 * theta_v, 0.25 * kPi + 0.5 * theta_v, 0.5 * kPi - theta_v}) {
    if (th > 0.0 && th < 0.5 * kPi) {
      const double t2 = std::tan(th) * std::tan(th);
      cuts.push_back(t2 / (alpha * alpha + t2));
    }
  }
  std::sort(cuts.begin(), cuts.end());
  std::vector<double> xi_nodes, xi_weights;
  for (std::size_t p = 0; p + 1 < cuts.size(); ++p) {
    const double lo = cuts[p], hi = cuts[p + 1];
    if (!(hi > lo)) continue;
    // xi = lo + (hi - lo) S(u), S(u) = 3u^2 - 2u^3: S' = 6u(1 - u) vanishes at both ends and
    // tames what is not smooth there: the azimuth range opening as sqrt at a cut, and
    // 1 / cos_h ~ 1 / sqrt(1 - xi) at xi = 1, where a grazing v still reflects into the upper
    // hemisphere (at mu = 0.03, r = 0.3 plain nodes converged like 1 / points).
    for (std::size_t q = 0; q < unit.nodes.size(); ++q) {
      const double u = unit.nodes[q];
      xi_nodes.push_back(lo + (hi - lo) * u * u * (3.0 - 2.0 * u));
      xi_weights.push_back((hi - lo) * 6.0 * u * (1.0 - u) * unit.weights[q]);
    }
  }
  const GaussLegendreRule& phi_unit = unit;
  double a = 0, b = 0;
  for (std::size_t i = 0; i < xi_nodes.size(); ++i) {
    const double xi = xi_nodes[i];
    const double tan2 = alpha * alpha * xi / (1.0 - xi);
    const double cos_h = 1.0 / std::sqrt(1.0 + tan2);
    const double sin_h = std::sqrt(tan2) * cos_h;
    // v = (sin_v, 0, m), h = (sin_h cos phi, sin_h sin phi, cos_h), l = 2 (v.h) h - v. The
    // integrand is cut where l reaches the horizon, 2 (v.h) cos_h = m, and where v.h = 0: both
    // are cos phi = const, so the azimuths that count are [0, phi_max] and Gauss-Legendre
    // runs over that range only (over [0, pi] the cut made it converge like 1/points).
    double phi_max = kPi;
    const double k = sin_v * sin_h;
    if (k > 0.0) {
      const double horizon = m * (1.0 - 2.0 * cos_h * cos_h) / (2.0 * k * cos_h);
      const double facing = -m * cos_h / k;
      const double c = std::max(horizon, facing);
      if (c >= 1.0) continue;
      phi_max = std::acos(std::max(-1.0, c));
    } else if (2.0 * cos_h * cos_h <= 1.0) {
      continue;  // v = n: l is below the horizon for every azimuth once theta_h >= 45 degrees
    }
    for (std::size_t j = 0; j < phi_unit.nodes.size(); ++j) {
      const double phi = phi_max * phi_unit.nodes[j];
      const double vh = k * std::cos(phi) + m * cos_h;
      const double mu_l = 2.0 * vh * cos_h - m;
      if (!(vh > 0.0) || !(mu_l > 0.0)) continue;
      const double w = xi_weights[i] * phi_max * phi_unit.weights[j] * ggx_g2(alpha, mu_l, m) * vh / (m * cos_h);
      const double c = 1.0 - vh;
      const double fc = c * c * c * c * c;
      a += w * (1.0 - fc);
      b += w * fc;
    }
  }
  // (1 / 2pi) over phi in [0, 2pi) is (1 / pi) over [0, pi] for an even integrand.
  return {a / kPi, b / kPi};
}

double ggx_average_albedo(double roughness, int points) {
  const GaussLegendreRule rule = gauss_legendre(32, 0.0, 1.0);
  double sum = 0;
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    const DirectionalAlbedo d = ggx_directional_albedo(rule.nodes[i], roughness, points);
    sum += rule.weights[i] * (d.scale + d.bias) * rule.nodes[i];
  }
  return 2.0 * sum;
}

namespace {

void fill(DfgTable& t, int points) {
  const int n = t.size;
  t.scale.assign(static_cast<std::size_t>(n) * n, 0.0f);
  t.bias.assign(static_cast<std::size_t>(n) * n, 0.0f);
  t.average.assign(static_cast<std::size_t>(n), 0.0f);
  t.points = points;
  tbb::parallel_for(0, n, [&](int j) {
    const double r = (j + 0.5) / n;
    for (int i = 0; i < n; ++i) {
      const DirectionalAlbedo d = ggx_directional_albedo((i + 0.5) / n, r, points);
      t.scale[static_cast<std::size_t>(j) * n + i] = static_cast<float>(d.scale);
      t.bias[static_cast<std::size_t>(j) * n + i] = static_cast<float>(d.bias);
    }
    t.average[static_cast<std::size_t>(j)] = static_cast<float>(ggx_average_albedo(r, points));
  });
}

}  // namespace

DfgTable make_dfg_table(int size, int points) {
  if (size < 2 || size > 1024) {
    throw Error(ErrorCode::kInvalidArgument, "DFG table: size must lie in [2, 1024], got " + std::to_string(size));
  }
  if (points < 8 || points > 1024) {
    throw Error(ErrorCode::kInvalidArgument, "DFG table: points must lie in [8, 1024], got " + std::to_string(points));
  }
  DfgTable t, finer;
  t.size = finer.size = size;
  fill(t, points);
  fill(finer, 2 * points);
  double err = 0;
  for (std::size_t k = 0; k < t.scale.size(); ++k) {
    err = std::max(err, static_cast<double>(std::fabs(t.scale[k] - finer.scale[k])));
    err = std::max(err, static_cast<double>(std::fabs(t.bias[k] - finer.bias[k])));
  }
  for (std::size_t k = 0; k < t.average.size(); ++k) {
    err = std::max(err, static_cast<double>(std::fabs(t.average[k] - finer.average[k])));
  }
  // The finer table is the better one: keep it, and state the difference as its error (an
  // upper estimate, the coarser one's).
  finer.quadrature_error = err;
  return finer;
}

const DfgTable& shared_dfg_table() {
  static const DfgTable table = make_dfg_table();  // C++11 magic statics: made once, thread-safe
  return table;
}

EnvMap dfg_image(const DfgTable& table) {
  const int n = table.size;
  EnvMap img(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * n + i;
      img.set(i, j, Rgb(table.scale[k], table.bias[k], table.average[static_cast<std::size_t>(j)]));
    }
  return img;
}

DfgSample dfg_lookup(const DfgTable& table, double mu, double roughness) {
  const int n = table.size;
  const auto coord = [n](double v, int& i0, double& f) {
    const double x = std::clamp(v * n - 0.5, 0.0, n - 1.0);
    i0 = std::min(static_cast<int>(std::floor(x)), n - 2);
    f = x - i0;
  };
  int i0, j0;
  double fx, fy;
  coord(mu, i0, fx);
  coord(roughness, j0, fy);
  const auto at = [&](const std::vector<float>& v, int i, int j) {
    return static_cast<double>(v[static_cast<std::size_t>(j) * n + i]);
  };
  const auto bilinear = [&](const std::vector<float>& v) {
    return (1 - fy) * ((1 - fx) * at(v, i0, j0) + fx * at(v, i0 + 1, j0)) +
           fy * ((1 - fx) * at(v, i0, j0 + 1) + fx * at(v, i0 + 1, j0 + 1));
  };
  DfgSample s;
  s.scale = bilinear(table.scale);
  s.bias = bilinear(table.bias);
  s.average = (1 - fy) * table.average[static_cast<std::size_t>(j0)] + fy * table.average[static_cast<std::size_t>(j0) + 1];
  return s;
}

double multiscatter_specular(const DfgSample& s, double f0, bool compensate) {
  const double single = f0 * s.scale + s.bias;
  if (!compensate) return single;
  const double e = s.scale + s.bias;
  if (!(e > 0.0)) return single;
  const double f_avg = f0 + (1.0 - f0) / 21.0;
  const double f_ms = f_avg * s.average / (1.0 - f_avg * (1.0 - s.average));
  return single * (1.0 + f_ms * (1.0 - e) / e);
}

}  // namespace ibl
