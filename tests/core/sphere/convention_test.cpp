#include "ibl/convention.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ibl/error.h"
#include "sphere/rng.h"

namespace ibl {
namespace {

constexpr Convention kAll[] = {Convention::kBlender, Convention::kPovRay, Convention::kGlsl};

// Distance between two positions along s, which is periodic.
double seam_distance(double a, double b) {
  const double d = std::fabs(a - b);
  return std::min(d, 1.0 - d);
}

Vec3 unit(const Vec3& v) { return v / v.length(); }

// Random unit directions, uniform on the sphere (built here, not with the library's samplers).
std::vector<Vec3> random_directions(int n, std::uint64_t seed) {
  Pcg32 rng(seed, 3);
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    const double z = 2.0 * rng.next_double() - 1.0;
    const double phi = kTwoPi * rng.next_double();
    const double r = std::sqrt(1.0 - z * z);
    out.push_back(unit(Vec3(r * std::cos(phi), r * std::sin(phi), z)));
  }
  return out;
}

// The axes, both sides of every seam, and directions close to the poles.
std::vector<Vec3> special_directions() {
  std::vector<Vec3> out = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0),
                           Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  for (double e : {1e-3, 1e-8, 1e-12, 1e-15, 1e-200}) {
    for (double sx : {-1.0, 1.0}) {
      // Just either side of the half-planes y = 0 (the seams of all conventions).
      out.push_back(unit(Vec3(sx, e, 0.3)));
      out.push_back(unit(Vec3(sx, -e, -0.3)));
      // Close to the poles, in several azimuths.
      for (double sz : {-1.0, 1.0}) {
        out.push_back(unit(Vec3(sx * e, 0, sz)));
        out.push_back(unit(Vec3(0, sx * e, sz)));
        out.push_back(unit(Vec3(sx * e, -e, sz)));
      }
    }
  }
  for (int k = 1; k <= 15; ++k) {
    const double z = 1.0 - std::pow(10.0, -k);
    const double r = std::sqrt(1.0 - z * z);
    out.push_back(Vec3(r * 0.6, r * 0.8, z));
    out.push_back(Vec3(-r * 0.8, r * 0.6, -z));
  }
  return out;
}

TEST(Convention, DirectionToImageToDirectionRoundTrips) {
  std::vector<Vec3> dirs = random_directions(100000, 1);
  const std::vector<Vec3> special = special_directions();
  dirs.insert(dirs.end(), special.begin(), special.end());
  for (Convention c : kAll) {
    double worst = 0;
    for (const Vec3& d : dirs) {
      const Vec2 st = direction_to_image(c, d);
      ASSERT_GE(st.x, 0.0);
      ASSERT_LT(st.x, 1.0);
      ASSERT_GE(st.y, 0.0);
      ASSERT_LE(st.y, 1.0);
      const Vec3 back = image_to_direction(c, st.x, st.y);
      const double err = (back - d).length();
      worst = std::max(worst, err);
      ASSERT_LT(err, 1e-12) << convention_name(c) << " d = " << d << " st = " << st
                            << " back = " << back;
    }
    std::cout << "[ measured ] " << convention_name(c)
              << ": direction -> image -> direction max error " << worst << "\n";
  }
}

TEST(Convention, UnnormalisedDirectionsMapLikeTheirUnitVector) {
  for (Convention c : kAll) {
    for (const Vec3& d : random_directions(1000, 2)) {
      for (double scale : {1e-3, 7.5, 1e6}) {
        const Vec2 a = direction_to_image(c, d);
        const Vec2 b = direction_to_image(c, d * scale);
        EXPECT_LT(seam_distance(a.x, b.x), 1e-14);
        EXPECT_NEAR(a.y, b.y, 1e-14);
      }
    }
  }
}

TEST(Convention, ImageToDirectionToImageRoundTrips) {
  Pcg32 rng(5, 5);
  std::vector<Vec2> points;
  for (int i = 0; i < 100000; ++i) {
    // Keep away from the exact poles, where s is not defined.
    points.emplace_back(rng.next_double(), 1e-6 + (1.0 - 2e-6) * rng.next_double());
  }
  for (double s : {0.0, 1e-15, 0.25, 0.5, 0.75, std::nextafter(1.0, 0.0), 1.0 - 1e-12}) {
    for (double t : {1e-9, 1e-4, 0.25, 0.5, 0.75, 1.0 - 1e-4, 1.0 - 1e-9}) {
      points.emplace_back(s, t);
    }
  }
  for (Convention c : kAll) {
    for (const Vec2& st : points) {
      const Vec3 d = image_to_direction(c, st.x, st.y);
      ASSERT_NEAR(d.length(), 1.0, 1e-15);
      const Vec2 back = direction_to_image(c, d);
      ASSERT_LT(seam_distance(back.x, st.x), 1e-12) << convention_name(c) << " st = " << st;
      ASSERT_NEAR(back.y, st.y, 1e-12) << convention_name(c) << " st = " << st;
    }
  }
}

TEST(Convention, ImageToDirectionWrapsSAndClampsT) {
  for (Convention c : kAll) {
    for (double s : {0.1, 0.5, 0.9}) {
      for (double t : {0.2, 0.7}) {
        const Vec3 d = image_to_direction(c, s, t);
        EXPECT_LT((image_to_direction(c, s + 1.0, t) - d).length(), 1e-12);
        EXPECT_LT((image_to_direction(c, s - 3.0, t) - d).length(), 1e-12);
      }
      EXPECT_LT((image_to_direction(c, s, -0.5) - Vec3(0, 0, 1)).length(), 1e-15);
      EXPECT_LT((image_to_direction(c, s, 1.5) - Vec3(0, 0, -1)).length(), 1e-15);
    }
  }
}

void expect_image(Convention c, const Vec3& d, double s, double t) {
  const Vec2 st = direction_to_image(c, d);
  EXPECT_LT(seam_distance(st.x, s), 1e-15) << convention_name(c) << " d = " << d << " s = " << st.x;
  EXPECT_NEAR(st.y, t, 1e-15) << convention_name(c) << " d = " << d;
}

TEST(Convention, BlenderAnchorPoints) {
  const Convention c = Convention::kBlender;
  expect_image(c, Vec3(1, 0, 0), 0.5, 0.5);   // +X at the image centre
  expect_image(c, Vec3(0, 1, 0), 0.25, 0.5);  // +Y a quarter from the left
  expect_image(c, Vec3(0, -1, 0), 0.75, 0.5);
  expect_image(c, Vec3(-1, 0, 0), 0.0, 0.5);  // -X on the seam
  EXPECT_NEAR(direction_to_image(c, Vec3(0, 0, 1)).y, 0.0, 1e-15);  // +Z: top row
  EXPECT_NEAR(direction_to_image(c, Vec3(0, 0, -1)).y, 1.0, 1e-15);
  // 45 degrees up, towards +X: v = 0.5 + asin(z)/pi = 0.75, t = 1 - v.
  expect_image(c, unit(Vec3(1, 0, 1)), 0.5, 0.25);
  // The measured formula itself: u = 0.5 - atan2(y, x) / 2pi, v = 0.5 + asin(z) / pi.
  for (const Vec3& d : random_directions(10000, 9)) {
    double u = 0.5 - std::atan2(d.y, d.x) / kTwoPi;
    const double v = 0.5 + std::asin(d.z) / kPi;
    const Vec2 st = direction_to_image(c, d);
    ASSERT_LT(seam_distance(st.x, u), 1e-12) << d;
    ASSERT_NEAR(st.y, 1.0 - v, 1e-9) << d;  // asin loses digits near the poles
  }
}

TEST(Convention, PovRayAndGlslAnchorPoints) {
  for (Convention c : {Convention::kPovRay, Convention::kGlsl}) {
    expect_image(c, Vec3(1, 0, 0), 0.0, 0.5);   // +X at the left edge
    expect_image(c, Vec3(0, 1, 0), 0.25, 0.5);  // +Y a quarter from the left
    expect_image(c, Vec3(-1, 0, 0), 0.5, 0.5);
    expect_image(c, Vec3(0, -1, 0), 0.75, 0.5);
    EXPECT_NEAR(direction_to_image(c, Vec3(0, 0, 1)).y, 0.0, 1e-15);
    EXPECT_NEAR(direction_to_image(c, Vec3(0, 0, -1)).y, 1.0, 1e-15);
  }
}

TEST(Convention, PovRayMatchesMapType1InPovRaysOwnFrame) {
  // map_type 1 in POV coordinates: s = atan2(zp, xp) / 2pi mod 1, t = acos(yp) / pi.
  for (const Vec3& d : random_directions(10000, 11)) {
    const Vec3 p = blender_to_povray(d);
    double s = std::atan2(p.z, p.x) / kTwoPi;
    if (s < 0) s += 1.0;
    const double t = std::acos(p.y) / kPi;
    const Vec2 st = direction_to_image(Convention::kPovRay, d);
    ASSERT_LT(seam_distance(st.x, s), 1e-12) << d;
    ASSERT_NEAR(st.y, t, 1e-9) << d;  // acos loses digits near the poles
  }
}

TEST(Convention, GlslMatchesTheSeedsShader) {
  // longlat = (atan(d.y, d.x), acos(d.z)) / (2pi, pi), the first component taken mod 1.
  for (const Vec3& d : random_directions(10000, 13)) {
    double s = std::atan2(d.y, d.x) / kTwoPi;
    s -= std::floor(s);
    const double t = std::acos(d.z) / kPi;
    const Vec2 st = direction_to_image(Convention::kGlsl, d);
    ASSERT_LT(seam_distance(st.x, s), 1e-12) << d;
    ASSERT_NEAR(st.y, t, 1e-9) << d;
  }
}

TEST(Convention, BlenderToPovRayIsAnInvolutionThatFlipsHandedness) {
  for (const Vec3& d : random_directions(1000, 17)) {
    EXPECT_EQ(blender_to_povray(blender_to_povray(d)), d);
    EXPECT_EQ(povray_to_blender(blender_to_povray(d)), d);
    EXPECT_EQ(blender_to_povray(povray_to_blender(d)), d);
    EXPECT_DOUBLE_EQ(blender_to_povray(d).length(), d.length());
  }
  // The matrix of the map, column by column; it is linear.
  const Vec3 cx = blender_to_povray(Vec3(1, 0, 0));
  const Vec3 cy = blender_to_povray(Vec3(0, 1, 0));
  const Vec3 cz = blender_to_povray(Vec3(0, 0, 1));
  const Vec3 v(0.3, -1.7, 2.9);
  EXPECT_LT((blender_to_povray(v) - (cx * v.x + cy * v.y + cz * v.z)).length(), 1e-15);
  const double det = cx.dot(cy.cross(cz));
  EXPECT_EQ(det, -1.0);
  // Blender's up (+Z) is POV's up (+Y).
  EXPECT_EQ(cz, Vec3(0, 1, 0));
  EXPECT_EQ(cx, Vec3(1, 0, 0));
}

TEST(Convention, NamesParseBackAndUnknownNamesAreRejected) {
  for (Convention c : kAll) EXPECT_EQ(parse_convention(convention_name(c)), c);
  EXPECT_EQ(parse_convention("pov"), Convention::kPovRay);
  for (const char* bad : {"", "foo", "equirect", "blender ", " povray", "glsl2", "latlong"}) {
    try {
      parse_convention(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << bad;
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ibl
