#include "ibl/bspline_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ibl/equirect.h"
#include "ibl/error.h"
#include "ibl/map_reader.h"
#include "sphere/rng.h"

namespace ibl {
namespace {

// A smooth function on the sphere with structure at every longitude and across the poles.
Rgb smooth(const Vec3& d) {
  const double a = std::exp(3.0 * (d.dot(Vec3(0.6, 0.0, 0.8)) - 1.0));  // a bump 37 degrees off the +z pole
  const double b = 0.5 + 0.3 * d.x * d.y + 0.2 * d.z;
  return Rgb(static_cast<float>(a + b), static_cast<float>(b), static_cast<float>(2.0 * a));
}

EnvMap sampled(int w, Convention c) {
  EnvMap m(w, w / 2, c);
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) m.set(x, y, smooth(m.texel_direction(x, y)));
  return m;
}

double max_diff(const Rgb& a, const Rgb& b) {
  return std::max({std::fabs(double(a.x) - b.x), std::fabs(double(a.y) - b.y), std::fabs(double(a.z) - b.z)});
}

// Directions: uniform, near both poles, and on the seam.
std::vector<Vec3> probe_dirs(Convention c) {
  std::vector<Vec3> dirs;
  Pcg32 rng(7, 3);
  for (int i = 0; i < 4000; ++i) {
    const double z = 2.0 * rng.next_double() - 1.0, phi = kTwoPi * rng.next_double();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  for (int i = 0; i < 400; ++i) {
    const double t = 0.08 * rng.next_double(), phi = kTwoPi * rng.next_double();
    dirs.push_back(Vec3(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t)));
    dirs.push_back(Vec3(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), -std::cos(t)));
    dirs.push_back(image_to_direction(c, 1e-4 * rng.next_double(), rng.next_double()));
    dirs.push_back(image_to_direction(c, 1.0 - 1e-4 * rng.next_double(), rng.next_double()));
  }
  return dirs;
}

TEST(Bspline, LineCoefficientsInterpolateTheSamplesPeriodically) {
  for (int n : {2, 3, 5, 31, 32, 33, 200}) {
    std::vector<double> s(static_cast<std::size_t>(n)), c;
    Pcg32 rng(static_cast<std::uint64_t>(n), 1);
    for (double& v : s) v = rng.next_double() * 10.0 - 3.0;
    c = s;
    bspline_line_coefficients(c.data(), n);
    for (int k = 0; k < n; ++k) {
      const double back = (c[static_cast<std::size_t>((k + n - 1) % n)] + 4.0 * c[static_cast<std::size_t>(k)] +
                           c[static_cast<std::size_t>((k + 1) % n)]) / 6.0;
      EXPECT_NEAR(back, s[static_cast<std::size_t>(k)], 1e-12) << "n " << n << " k " << k;
    }
  }
}

TEST(Bspline, WeightsArePartitionOfUnityAndInterpolateAtCentres) {
  double w[4];
  for (double t : {0.0, 0.25, 0.5, 0.9}) {
    bspline_weights(t, w);
    EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-15);
    // the first moment: the spline of c[k] = k is k itself (at position 1 + t)
    EXPECT_NEAR(w[1] + 2 * w[2] + 3 * w[3], 1.0 + t, 1e-15);
  }
  bspline_weights(0.0, w);
  EXPECT_NEAR(w[0], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(w[1], 4.0 / 6.0, 1e-15);
  EXPECT_NEAR(w[2], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(w[3], 0.0, 1e-15);
}

TEST(Bspline, ReadsBackItsSamplesAtTexelCentres) {
  for (Convention c : {Convention::kBlender, Convention::kPovRay}) {
    EnvMap m(64, 32, c);
    Pcg32 rng(5, 9);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 64; ++x)
        m.set(x, y, Rgb(rng.next_float() * 4.0f, rng.next_float(), 0.1f + rng.next_float()));
    const BsplineMap s(m);
    ASSERT_EQ(s.coefficients().width(), 64);
    ASSERT_EQ(s.coefficients().height(), 32 + 2 * BsplineMap::kPadRows);
    const EnvMap back = s.samples();
    double worst = 0, worst_lookup = 0;
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 64; ++x) {
        worst = std::max(worst, max_diff(back.at(x, y), m.at(x, y)));
        worst_lookup = std::max(worst_lookup, max_diff(s.lookup(m.texel_direction(x, y)), m.at(x, y)));
      }
    }
    EXPECT_LT(worst, 2e-5);
    EXPECT_LT(worst_lookup, 2e-5);
  }
}

// Against the closed form: the spline's error falls as h^4 (bilinear's as h^2), near the
// poles and on the seam too, and at 64 wide it is already far below bilinear's.
TEST(Bspline, ConvergesAtFourthOrderEverywhereOnTheSphere) {
  for (Convention c : {Convention::kBlender, Convention::kPovRay}) {
    const std::vector<Vec3> dirs = probe_dirs(c);
    double cubic[2], linear[2];
    for (int k = 0; k < 2; ++k) {
      const EnvMap m = sampled(k == 0 ? 64 : 128, c);
      const MapReader cub(m, Reader::kCubic), lin(m, Reader::kBilinear);
      cubic[k] = linear[k] = 0;
      for (const Vec3& d : dirs) {
        cubic[k] = std::max(cubic[k], max_diff(cub.lookup(d), smooth(d)));
        linear[k] = std::max(linear[k], max_diff(lin.lookup(d), smooth(d)));
      }
    }
    EXPECT_LT(cubic[0], 0.1 * linear[0]) << "cubic " << cubic[0] << " bilinear " << linear[0];
    EXPECT_GT(cubic[0] / cubic[1], 10.0) << cubic[0] << " -> " << cubic[1];  // h^4: 16
    EXPECT_LT(linear[0] / linear[1], 5.0);                                     // h^2: 4
  }
}

TEST(Bspline, RefusesSizesItCannotHold) {
  for (auto [w, h] : std::vector<std::pair<int, int>>{{63, 32}, {64, 1}}) {
    try {
      BsplineMap s{EnvMap(w, h)};
      ADD_FAILURE() << "accepted " << w << "x" << h;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kBadSize);
    }
  }
  try {
    BsplineMap::from_coefficients(EnvMap(64, 5));
    ADD_FAILURE() << "accepted 64x5 coefficients";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBadSize);
    EXPECT_NE(std::string(e.what()).find("64x5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_reader("bicubic"), Error);
  EXPECT_EQ(parse_reader(reader_name(Reader::kCubic)), Reader::kCubic);
}

}  // namespace
}  // namespace ibl
