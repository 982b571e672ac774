#include "ibl/equirect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace ibl {
namespace {

constexpr Convention kAll[] = {Convention::kBlender, Convention::kPovRay, Convention::kGlsl};

const std::vector<std::pair<int, int>> kSizes = {{4, 2},      {5, 3},      {7, 4},
                                                 {64, 32},    {1023, 511}, {1024, 512},
                                                 {8192, 4096}};

TEST(Equirect, TexelSolidAnglesSumToFourPi) {
  for (const auto& [w, h] : kSizes) {
    long double sum = 0;
    for (int y = 0; y < h; ++y) sum += static_cast<long double>(w) * texel_solid_angle(w, h, y);
    const double rel = std::fabs(static_cast<double>(sum) - kFourPi) / kFourPi;
    EXPECT_LT(rel, 1e-6) << w << "x" << h;
    // Rounding only: the texel formula telescopes.
    EXPECT_LT(rel, 1e-12) << w << "x" << h;
  }
}

TEST(Equirect, TexelSolidAngleIsTheClosedForm) {
  for (const auto& [w, h] : kSizes) {
    for (int y = 0; y < h; ++y) {
      // dphi (cos theta_top - cos theta_bottom), in long double to keep the poles' digits.
      const long double pi = 3.141592653589793238462643383279502884L;
      const long double expected = (2.0L * pi / w) * (std::cos(pi * y / h) - std::cos(pi * (y + 1) / h));
      const double got = texel_solid_angle(w, h, y);
      ASSERT_GT(got, 0.0);
      // Near the south pole sin((a+b)/2) takes an argument close to pi, whose rounding
      // costs about 1e-12 relative in the last row of 8192 x 4096.
      ASSERT_NEAR(got / static_cast<double>(expected), 1.0, 1e-11) << w << "x" << h << " row " << y;
    }
  }
}

TEST(Equirect, TexelSolidAnglesAreSymmetricAboutTheEquator) {
  for (const auto& [w, h] : kSizes) {
    for (int y = 0; y < h; ++y) {
      const double a = texel_solid_angle(w, h, y);
      const double b = texel_solid_angle(w, h, h - 1 - y);
      ASSERT_NEAR(a / b, 1.0, 1e-11) << w << "x" << h << " row " << y;
    }
    // The equator rows are the largest, the pole rows the smallest.
    EXPECT_LT(texel_solid_angle(w, h, 0), texel_solid_angle(w, h, h / 2));
  }
}

TEST(Equirect, TexelSolidAngleDoesNotDependOnConventionOrColumn) {
  // A texel's solid angle is a function of its row only: the directions through the centres
  // of a row lie on one circle of latitude, evenly spaced.
  for (Convention c : kAll) {
    const int w = 7, h = 4;
    for (int y = 0; y < h; ++y) {
      const double z = texel_direction(c, w, h, 0, y).z;
      for (int x = 1; x < w; ++x) {
        const Vec3 a = texel_direction(c, w, h, x - 1, y);
        const Vec3 b = texel_direction(c, w, h, x, y);
        EXPECT_NEAR(b.z, z, 1e-15);
        const double rho2 = a.x * a.x + a.y * a.y;
        // Neighbours are 2pi / w apart in azimuth.
        EXPECT_NEAR((a.x * b.x + a.y * b.y) / rho2, std::cos(kTwoPi / w), 1e-12);
      }
      // Texel centres sit half a row in from the row's edges: theta = pi (y + 0.5) / h.
      EXPECT_NEAR(z, std::cos(kPi * (y + 0.5) / h), 1e-15);
    }
  }
}

TEST(Equirect, TexelCentreDirectionsFallInTheirTexel) {
  for (Convention c : kAll) {
    for (const auto& [w, h] : kSizes) {
      // Every texel up to 1024 x 512; on 8192 x 4096 every row, the first and last columns
      // and a stride of columns.
      const bool all = w * static_cast<long>(h) <= 1024 * 512;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          if (!all && !(x < 16 || x >= w - 16 || x % 61 == 0)) continue;
          const Vec3 d = texel_direction(c, w, h, x, y);
          ASSERT_NEAR(d.length(), 1.0, 1e-15);
          const TexelIndex t = direction_to_texel(c, w, h, d);
          ASSERT_EQ(t.x, x) << convention_name(c) << " " << w << "x" << h << " y " << y;
          ASSERT_EQ(t.y, y) << convention_name(c) << " " << w << "x" << h << " x " << x;
        }
      }
    }
  }
}

TEST(Equirect, DirectionToTexelAgreesWithTheImagePosition) {
  // Texel (x, y) covers s in [x/W, (x+1)/W), t in [y/H, (y+1)/H); the poles and the seam
  // stay on the grid.
  for (Convention c : kAll) {
    const int w = 5, h = 3;
    for (int i = 0; i <= 400; ++i) {
      for (int j = 0; j <= 200; ++j) {
        const double s = i / 400.0 * 0.999999 + 5e-7;
        const double t = j / 200.0;
        const Vec3 d = image_to_direction(c, s, t);
        const Vec2 st = direction_to_image(c, d);
        const TexelIndex tx = direction_to_texel(c, w, h, d);
        ASSERT_GE(tx.x, 0);
        ASSERT_LT(tx.x, w);
        ASSERT_GE(tx.y, 0);
        ASSERT_LT(tx.y, h);
        if (t > 0 && t < 1) {
          ASSERT_EQ(tx.x, static_cast<int>(st.x * w));
          ASSERT_EQ(tx.y, std::min(static_cast<int>(st.y * h), h - 1));
        }
      }
    }
    EXPECT_EQ(direction_to_texel(c, w, h, Vec3(0, 0, 1)).y, 0);
    EXPECT_EQ(direction_to_texel(c, w, h, Vec3(0, 0, -1)).y, h - 1);
  }
  // Blender: +X is the centre column of an odd width, -X the seam between last and first.
  EXPECT_EQ(direction_to_texel(Convention::kBlender, 5, 3, Vec3(1, 0, 0)).x, 2);
  EXPECT_EQ(direction_to_texel(Convention::kBlender, 5, 3, Vec3(-1, 1e-9, 0)).x, 0);
  EXPECT_EQ(direction_to_texel(Convention::kBlender, 5, 3, Vec3(-1, -1e-9, 0)).x, 4);
}

}  // namespace
}  // namespace ibl
