#include "ibl/bspline_map.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ibl/convention.h"
#include "ibl/error.h"

namespace ibl {

namespace {

// The pole of the sampled cubic B-spline's inverse filter 6 / (z + 4 + 1/z).
const double kPole = std::sqrt(3.0) - 2.0;

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

void bspline_weights(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t, u = 1.0 - t;
  w[0] = u * u * u / 6.0;
  w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  w[3] = t3 / 6.0;
}

void bspline_line_coefficients(double* line, int n) {
  if (n < 2) return;  // one sample: the coefficient is the sample itself
  // 1 / (z + 4 + 1/z) = -z1 / ((1 - z1/z)(1 - z1 z)): a causal and an anticausal first-order
  // recursion, then the gain -6 z1. Periodic: each starts from its infinite sum folded onto
  // one period, sum_i z1^i x[-i] / (1 - z1^n); z1^i falls below 1e-17 after 30 terms.
  const double z = kPole;
  const int terms = std::min(n, 32);
  const double fold = n <= 32 ? 1.0 / (1.0 - std::pow(z, n)) : 1.0;
  double sum = 0, zi = 1;
  for (int i = 0; i < terms; ++i, zi *= z) sum += zi * line[(n - i) % n];
  line[0] = sum * fold;
  for (int k = 1; k < n; ++k) line[k] += z * line[k - 1];
  // anticausal: y[k] = x[k] + z y[k+1], x the causal result; started at n-1 from
  // sum_i z^i x[(n-1+i) mod n]
  sum = 0;
  zi = 1;
  for (int i = 0; i < terms; ++i, zi *= z) sum += zi * line[(n - 1 + i) % n];
  line[n - 1] = sum * fold;
  for (int k = n - 2; k >= 0; --k) line[k] += z * line[k + 1];
  const double gain = -6.0 * z;
  for (int k = 0; k < n; ++k) line[k] *= gain;
}

double BsplineMap::padded_t(double t0, int height) {
  return (t0 * height + kPadRows) / (height + 2.0 * kPadRows);
}

BsplineMap::BsplineMap(const EnvMap& samples) {
  const int w = samples.width(), h = samples.height();
  if (samples.empty() || w % 2 != 0 || h < 2) {
    throw Error(ErrorCode::kBadSize, "a cubic B-spline map needs an even width and at least 2 rows, got " +
                                         size_text(w, h));
  }
  EnvMap c(w, h + 2 * kPadRows, samples.convention());
  // Along each row, into the padded image's rows kPadRows..
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<double> line(static_cast<std::size_t>(w));
    for (int ch = 0; ch < 3; ++ch) {
      for (int x = 0; x < w; ++x) line[static_cast<std::size_t>(x)] = samples.at(x, y)[ch];
      bspline_line_coefficients(line.data(), w);
      float* row = c.data() + 3 * static_cast<std::size_t>(y + kPadRows) * w;
      for (int x = 0; x < w; ++x) row[3 * x + ch] = static_cast<float>(line[static_cast<std::size_t>(x)]);
    }
  });
  // Along each meridian circle: down column x, then up column x + w/2.
  const int half = w / 2;
  tbb::parallel_for(0, half, [&](int x) {
    std::vector<double> line(2 * static_cast<std::size_t>(h));
    const int xo = x + half;
    for (int ch = 0; ch < 3; ++ch) {
      for (int y = 0; y < h; ++y) {
        line[static_cast<std::size_t>(y)] = c.at(x, y + kPadRows)[ch];
        line[static_cast<std::size_t>(2 * h - 1 - y)] = c.at(xo, y + kPadRows)[ch];
      }
      bspline_line_coefficients(line.data(), 2 * h);
      for (int y = 0; y < h; ++y) {
        c.data()[3 * (static_cast<std::size_t>(y + kPadRows) * w + x) + ch] = static_cast<float>(line[static_cast<std::size_t>(y)]);
        c.data()[3 * (static_cast<std::size_t>(y + kPadRows) * w + xo) + ch] =
            static_cast<float>(line[static_cast<std::size_t>(2 * h - 1 - y)]);
      }
    }
  });
  // The rows across each pole: padded row kPadRows - 1 - k is row k half a turn round, and
  // below the last row likewise.
  for (int k = 0; k < kPadRows; ++k) {
    for (int x = 0; x < w; ++x) {
      const int xo = (x + half) % w;
      c.set(x, kPadRows - 1 - k, c.at(xo, kPadRows + k));
      c.set(x, kPadRows + h + k, c.at(xo, kPadRows + h - 1 - k));
    }
  }
  coefficients_ = std::move(c);
}

BsplineMap BsplineMap::from_coefficients(EnvMap padded) {
  if (padded.empty() || padded.width() % 2 != 0 || padded.height() < 2 + 2 * kPadRows) {
    throw Error(ErrorCode::kBadSize, "cubic B-spline coefficients must be an even width by at least " +
                                         std::to_string(2 + 2 * kPadRows) + " rows (" + std::to_string(kPadRows) +
                                         " across each pole), got " + size_text(padded.width(), padded.height()));
  }
  BsplineMap m;
  m.coefficients_ = std::move(padded);
  return m;
}

Rgb BsplineMap::lookup(const Vec3& dir) const {
  const int w = width(), hp = coefficients_.height();
  const Vec2 st = direction_to_image(coefficients_.convention(), dir);
  const double fx = st.x * w - 0.5;
  const double fy = padded_t(st.y, height()) * hp - 0.5;
  const double x0 = std::floor(fx), y0 = std::floor(fy);
  double wx[4], wy[4];
  bspline_weights(fx - x0, wx);
  bspline_weights(fy - y0, wy);
  int xs[4];
  for (int i = 0; i < 4; ++i) {
    int x = (static_cast<int>(x0) - 1 + i) % w;
    xs[i] = x < 0 ? x + w : x;
  }
  double acc[3] = {0, 0, 0};
  for (int j = 0; j < 4; ++j) {
    const int y = std::clamp(static_cast<int>(y0) - 1 + j, 0, hp - 1);
    for (int i = 0; i < 4; ++i) {
      const Rgb v = coefficients_.at(xs[i], y);
      const double k = wy[j] * wx[i];
      for (int ch = 0; ch < 3; ++ch) acc[ch] += k * v[ch];
    }
  }
  return Rgb(static_cast<float>(acc[0]), static_cast<float>(acc[1]), static_cast<float>(acc[2]));
}

EnvMap BsplineMap::samples() const {
  const int w = width(), h = height();
  EnvMap s(w, h, coefficients_.convention());
  // At a texel centre the weights are (1, 4, 1) / 6 on each axis.
  constexpr double k[3] = {1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0};
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      double acc[3] = {0, 0, 0};
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
          const Rgb v = coefficients_.at((x - 1 + i + w) % w, y + kPadRows - 1 + j);
          for (int ch = 0; ch < 3; ++ch) acc[ch] += k[j] * k[i] * v[ch];
        }
      }
      s.set(x, y, Rgb(static_cast<float>(acc[0]), static_cast<float>(acc[1]), static_cast<float>(acc[2])));
    }
  });
  return s;
}

}  // namespace ibl
