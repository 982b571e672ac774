#include "ibl/shadow_catcher.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <iostream>
#include <vector>

#include "ibl/error.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"
#include "sphere/sequence.h"
#include "ibl/sky.h"

namespace ibl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double degrees(double d) { return d * kPi / 180.0; }

DiskLight make_sun(const Vec3& dir, double half_angle, const Rgb& e = Rgb(10, 9, 8)) {
  DiskLight sun;
  sun.direction = dir.normalized();
  sun.half_angle = half_angle;
  sun.extent = extent_of_half_angle(half_angle);
  sun.irradiance = e;
  return sun;
}

EnvMap constant_map(int w, int h, const Rgb& c) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, c);
  return m;
}

// The boundary between pred false (at lo) and pred true (at hi), by bisection.
double bisect(const std::function<bool(double)>& pred, double lo, double hi) {
  EXPECT_FALSE(pred(lo));
  EXPECT_TRUE(pred(hi));
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (pred(mid) ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<Vec3> awkward_axes() {
  return {Vec3(1, 0, 0),
          Vec3(-1, 0, 0),
          Vec3(0, 0, 1),
          Vec3(0, 0, -1),
          Vec3(0, 1e-8, -1).normalized(),
          Vec3(1e-4, -2e-4, -1).normalized(),
          Vec3(0, -1, 0),
          Vec3(1, 2, 3).normalized()};
}

// ---------------------------------------------------------------------------------------
// The cone sampler and the rays sun_visibility traces

TEST(ShadowCatcher, ConeSamplesStayInsideTheCone) {
  double worst = 0;  // largest (1 - cos theta) / extent seen, must be <= 1
  for (double alpha_deg : {0.25, 0.5, 2.0, 10.0, 45.0, 90.0}) {
    const double extent = extent_of_half_angle(degrees(alpha_deg));
    for (const Vec3& axis : awkward_axes()) {
      double sum_cos = 0;
      const int n = 4096;
      for (int i = 0; i < n + 3; ++i) {
        // The Sobol points and the corners of the unit square (u2 -> 1 is the rim).
        const Vec2 u = i < n ? sobol_2d(static_cast<std::uint32_t>(i), 17)
                             : Vec2(i == n ? 0.0 : 0.999999999, std::nextafter(1.0, 0.0));
        const Vec3 w = sample_uniform_cone(axis, extent, u);
        ASSERT_NEAR(w.length(), 1.0, 1e-14);
        const double one_minus_cos = 1.0 - w.dot(axis);
        worst = std::max(worst, one_minus_cos / extent);
        ASSERT_LE(one_minus_cos, extent * (1 + 1e-9) + 1e-15)
            << "axis " << axis << " alpha " << alpha_deg << " u " << u;
        if (i < n) sum_cos += w.dot(axis);
      }
      // The mean of cos theta under pdf 1/(2pi extent) is 1 - extent/2.
      EXPECT_NEAR(sum_cos / n, 1.0 - 0.5 * extent, 1e-4 * extent) << axis << " " << alpha_deg;
    }
  }
  std::cout << "[ measured ] cone samples: max (1 - cos theta) / extent = " << worst << "\n";
}

TEST(ShadowCatcher, SunVisibilityTracesOnlyRaysInsideTheSun) {
  for (const Vec3& axis : awkward_axes()) {
    for (double alpha_deg : {0.25, 5.0, 90.0}) {
      const DiskLight sun = make_sun(axis, degrees(alpha_deg));
      const Vec3 p(0.5, -1.5, 2.0);
      int rays = 0;
      bool ok = true;
      const OcclusionFn recorder = [&](const Vec3& o, const Vec3& d, double t_max) {
        ++rays;
        ok = ok && o == p && t_max == kInf && std::abs(d.length() - 1.0) < 1e-14 &&
             1.0 - d.dot(sun.direction) <= sun.extent * (1 + 1e-9) + 1e-15;
        return false;
      };
      // The normal is the sun direction itself, so every sample has weight > 0 and is traced.
      EXPECT_EQ(sun_visibility(p, axis, sun, recorder, 256, 3), 1.0);
      EXPECT_EQ(rays, 256);
      EXPECT_TRUE(ok) << axis << " " << alpha_deg;
    }
  }
}

TEST(ShadowCatcher, SunVisibilityEdgeCases) {
  const OcclusionFn nothing = [](const Vec3&, const Vec3&, double) { return false; };
  const OcclusionFn everything = [](const Vec3&, const Vec3&, double) { return true; };
  const DiskLight sun = make_sun(Vec3(0.3, 0.2, 1), degrees(3));
  EXPECT_EQ(sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, 1), sun, nothing, 64, 1), 1.0);
  EXPECT_EQ(sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, 1), sun, everything, 64, 1), 0.0);
  // A point sun traces one ray.
  const DiskLight point = make_sun(Vec3(0, 0, 1), 0.0);
  EXPECT_EQ(sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, 1), point, everything, 64, 1), 0.0);
  // Below the horizon: nothing to shadow.
  EXPECT_EQ(sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, -1), sun, everything, 64, 1), 1.0);
  auto expect_invalid = [](const std::function<void()>& f) {
    try {
      f();
      ADD_FAILURE() << "no throw";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    }
  };
  expect_invalid([&] { sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, 0), sun, nothing, 64, 1); });
  expect_invalid([&] { sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, 1), sun, nothing, 0, 1); });
  expect_invalid([&] { sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, 1), sun, OcclusionFn(), 8, 1); });
  expect_invalid([&] {
    DiskLight bad = sun;
    bad.extent = 3;
    sun_visibility(Vec3(0, 0, 0), Vec3(0, 0, 1), bad, nothing, 8, 1);
  });
}

// ---------------------------------------------------------------------------------------
// Nothing above the plane: exactly 1

TEST(ShadowCatcher, RatioIsExactlyOneWithNothingAboveThePlane) {
  Pcg32 rng(5, 9);
  EnvMap noise(32, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x)
      noise.set(x, y, Rgb(rng.next_float() * 5, rng.next_float(), rng.next_float() * 0.1f));
  const std::vector<EnvMap> maps = {make_sky(64, 32), constant_map(16, 8, Rgb(1, 1, 1)), noise,
                                    EnvMap()};
  const std::vector<CatcherPlane> planes = {horizontal_plane(0.0), horizontal_plane(-2.5),
                                            CatcherPlane{Vec3(1, 2, 3), Vec3(0.3, -0.4, 1.0)},
                                            CatcherPlane{Vec3(0, 0, 0), Vec3(1, 0, 0)}};
  const std::vector<Vec3> suns = {Vec3(0, 0, 1),  Vec3(1, 0, 0),        Vec3(-1, 0, 0),
                                  Vec3(0, 0, -1), Vec3(0.5, 0.5, 0.05), Vec3(-0.2, 0.9, 0.4)};
  int checked = 0;
  for (const CatcherPlane& plane : planes) {
    const Vec3 n = plane.normal.normalized();
    // Occluders strictly below the plane (and far away to the side, below it too).
    SimpleScene scene;
    scene.spheres.push_back({plane.point - n * 2.0, 1.5});
    const Vec3 c = plane.point - n * 7.0;
    scene.boxes.push_back({c - Vec3(3, 3, 3), c + Vec3(3, 3, 3)});
    const std::vector<OcclusionFn> occluders = {make_occlusion(scene),
                                                make_occlusion(SimpleScene{})};
    for (const EnvMap& map : maps) {
      for (const Vec3& s : suns) {
        for (const OcclusionFn& occ : occluders) {
          CatcherSettings settings;
          settings.sun_samples = 16;
          settings.env_samples = 32;
          const ShadowCatcher catcher(plane, make_sun(s, degrees(4)), map, occ, settings);
          for (int k = 0; k < 3; ++k) {
            const Vec3 p = plane.point + Vec3(k * 0.7, -k * 1.3, k * 0.2);
            const CatcherSample r = catcher.evaluate(p, static_cast<std::uint32_t>(k));
            EXPECT_EQ(r.ratio.x, 1.0f);
            EXPECT_EQ(r.ratio.y, 1.0f);
            EXPECT_EQ(r.ratio.z, 1.0f);
            EXPECT_EQ(r.sun_visibility, 1.0);
            EXPECT_EQ(r.env_occluded, r.env_unoccluded);
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 4 * 4 * 6 * 2 * 3);
}

// ---------------------------------------------------------------------------------------
// A sphere of radius R, centre at height H above the plane z = h

constexpr double kR = 1.0, kH = 5.0, kFloor = 0.5;

OcclusionFn sphere_above(const Vec3& offset = Vec3(0, 0, 0)) {
  SimpleScene scene;
  scene.spheres.push_back({Vec3(0, 0, kFloor + kH) + offset, kR});
  return make_occlusion(scene);
}

TEST(ShadowCatcher, UmbraUnderTheSphereIsBlack) {
  // From the foot point the sphere covers the cap of angular radius asin(R/H) around +Z:
  // a sun of half-angle alpha < asin(R/H) straight up is hidden entirely (V = 0 exactly).
  const OcclusionFn occ = sphere_above();
  const double beta = std::asin(kR / kH);
  const Vec3 foot(0, 0, kFloor), up(0, 0, 1);
  for (double f : {0.1, 0.5, 0.99}) {
    const DiskLight sun = make_sun(up, f * beta);
    EXPECT_EQ(sun_visibility(foot, up, sun, occ, 1024, 1), 0.0) << f;
  }
  // Just larger than the sphere: the rim shows.
  const double v = sun_visibility(foot, up, make_sun(up, 1.02 * beta), occ, 1024, 1);
  std::cout << "[ measured ] alpha = 1.02 asin(R/H): V = " << v
            << " (exact 1 - (1-cos b)/(1-cos a) unweighted ~ "
            << 1 - (1 - std::cos(beta)) / (1 - std::cos(1.02 * beta)) << ")\n";
  EXPECT_GT(v, 0.0);
  EXPECT_LT(v, 0.1);

  // With only the sun lighting the catcher, the ratio in the umbra is exactly 0.
  const ShadowCatcher catcher(horizontal_plane(kFloor), make_sun(up, 0.5 * beta), EnvMap(), occ);
  const Rgb r = catcher.ratio(foot, 0);
  EXPECT_EQ(r.x, 0.0f);
  EXPECT_EQ(r.y, 0.0f);
  EXPECT_EQ(r.z, 0.0f);
}

TEST(ShadowCatcher, PenumbraWidthMatchesTheClosedForm) {
  // Sun straight up with half-angle alpha; a point at distance rho from the foot sees the
  // sphere as a cap of radius beta = asin(R / sqrt(H^2 + rho^2)) centred gamma = atan(rho/H)
  // from the zenith. The two caps are disjoint (V = 1) for gamma >= beta + alpha and the sun
  // lies inside the sphere (V = 0) for gamma <= beta - alpha. With rho = H tan gamma,
  // sin(gamma -+ alpha) = (R/H) cos gamma gives tan gamma = (R/H +- sin alpha) / cos alpha:
  //   rho_inner = (R - H sin alpha) / cos alpha,  rho_outer = (R + H sin alpha) / cos alpha,
  //   width = rho_outer - rho_inner = 2 H tan alpha   (exact, H = height of the centre).
  const OcclusionFn occ = sphere_above();
  const Vec3 up(0, 0, 1);
  for (double alpha_deg : {0.5, 2.0, 5.0}) {
    const double alpha = degrees(alpha_deg);
    const DiskLight sun = make_sun(up, alpha);
    const int samples = 4096;
    auto v_at = [&](double rho) {
      return sun_visibility(Vec3(rho, 0, kFloor), up, sun, occ, samples, 2);
    };
    const double inner = bisect([&](double rho) { return v_at(rho) > 0.0; }, 0.0, 2.0 * kR);
    const double outer = bisect([&](double rho) { return v_at(rho) >= 1.0; }, 0.0, 3.0 * kR);
    const double inner_exact = (kR - kH * std::sin(alpha)) / std::cos(alpha);
    const double outer_exact = (kR + kH * std::sin(alpha)) / std::cos(alpha);
    const double width_exact = 2.0 * kH * std::tan(alpha);
    std::cout << "[ measured ] alpha " << alpha_deg << " deg: inner edge " << inner << " (exact "
              << inner_exact << "), outer " << outer << " (exact " << outer_exact << "), width "
              << outer - inner << " (exact 2 H tan alpha = " << width_exact << ")\n";
    // The samples reach to within ~1% of the disk's rim, so the sampled penumbra is a little
    // narrower than the true one, never wider.
    EXPECT_NEAR(outer - inner, width_exact, 0.01 * width_exact);
    EXPECT_LE(outer - inner, width_exact * (1 + 1e-9));
    EXPECT_NEAR(inner, inner_exact, 0.005 * width_exact);
    EXPECT_NEAR(outer, outer_exact, 0.005 * width_exact);
  }
}

// The angle between two unit vectors, accurate at small angles too.
double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).length(), a.dot(b));
}

TEST(ShadowCatcher, ObliqueShadowIsCentredOnTheProjectedCentre) {
  // A point sun along d: the shadow is the section of the cylinder of radius R around the
  // line c + s d by the plane, an ellipse centred at p0 = c - (c_z - h) / d_z d, semi-axes
  // R / d_z along the sun's azimuth and R across it.
  //
  // A disk sun of half-angle alpha at elevation e: in the vertical plane through c and d
  // (x horizontal toward the sun, from the foot of c), a ray of elevation eps tangent to the
  // sphere meets the plane at x(eps) = -H cot eps +- R / sin eps, both increasing in eps.
  // The sun's cap and the sphere's cap (seen from a point of that plane) are centred on the
  // same great circle, so the extreme rays are the disk's top and bottom (eps = e +- alpha):
  //   penumbra's outer edges (V < 1):  x+(e + alpha),  x-(e - alpha)
  //   umbra's edges (V = 0):           x+(e - alpha),  x-(e + alpha),
  // measured from p0 (x = -H cot e). To first order the umbra's centre moves toward the sun
  // by R alpha cos e / sin^2 e and the outer edge's away from it by the same; both move by
  // -H alpha^2 cos e / sin^3 e. Across the sun the shadow is symmetric about p0 (a mirror
  // plane); there the edges solve the exact cap conditions angle(d, c - p) = asin(R/|c - p|)
  // +- alpha, found by bisection.
  const Vec3 centre(0.3, -0.7, kFloor + kH);
  SimpleScene scene;
  scene.spheres.push_back({centre, kR});
  const OcclusionFn occ = make_occlusion(scene);
  const double elevation = degrees(40), azimuth = degrees(30);
  const Vec3 d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
               std::sin(elevation));
  const Vec3 p0 = centre - d * ((centre.z - kFloor) / d.z);
  const Vec3 along = Vec3(d.x, d.y, 0).normalized();
  const Vec3 across(-along.y, along.x, 0);
  const Vec3 up(0, 0, 1);

  {
    const DiskLight sun = make_sun(d, 0.0);
    auto lit = [&](const Vec3& p) { return sun_visibility(p, up, sun, occ, 1, 4) >= 1.0; };
    EXPECT_EQ(sun_visibility(p0, up, sun, occ, 1, 4), 0.0);
    for (const Vec3& axis : {along, across}) {
      const double plus = bisect([&](double s) { return lit(p0 + axis * s); }, 0.0, 3.0 / d.z);
      const double minus = bisect([&](double s) { return lit(p0 - axis * s); }, 0.0, 3.0 / d.z);
      const double semi_exact = axis == along ? kR / d.z : kR;
      std::cout << "[ measured ] point sun, " << (axis == along ? "along" : "across")
                << " the sun: shadow centre offset " << 0.5 * (plus - minus) << " (0), half-axis "
                << 0.5 * (plus + minus) << " (" << semi_exact << ")\n";
      EXPECT_NEAR(0.5 * (plus - minus), 0.0, 1e-9);
      EXPECT_NEAR(0.5 * (plus + minus), semi_exact, 1e-9);
    }
  }

  const double hh = centre.z - kFloor;
  auto x_plus = [&](double eps) {
    return -hh / std::tan(eps) + kR / std::sin(eps) + hh / std::tan(elevation);
  };
  auto x_minus = [&](double eps) {
    return -hh / std::tan(eps) - kR / std::sin(eps) + hh / std::tan(elevation);
  };
  for (double alpha_deg : {0.5, 2.0}) {
    const double alpha = degrees(alpha_deg);
    const DiskLight sun = make_sun(d, alpha);
    auto v_at = [&](const Vec3& p) { return sun_visibility(p, up, sun, occ, 4096, 4); };
    // The exact cap conditions (a point p off the vertical plane too).
    auto lit_exact = [&](const Vec3& p) {
      const Vec3 to_c = centre - p;
      return angle_between(d, to_c.normalized()) >= std::asin(kR / to_c.length()) + alpha;
    };
    auto dark_exact = [&](const Vec3& p) {
      const Vec3 to_c = centre - p;
      return angle_between(d, to_c.normalized()) <= std::asin(kR / to_c.length()) - alpha;
    };
    EXPECT_EQ(v_at(p0), 0.0);
    struct Edge {
      const char* name;
      double got, exact;
    };
    auto edge = [&](const Vec3& dir, bool outer) {
      if (outer) return bisect([&](double s) { return v_at(p0 + dir * s) >= 1.0; }, 0.0, 3.0 / d.z);
      return bisect([&](double s) { return v_at(p0 + dir * s) > 0.0; }, 0.0, 3.0 / d.z);
    };
    auto edge_exact = [&](const Vec3& dir, bool outer) {
      if (outer) return bisect([&](double s) { return lit_exact(p0 + dir * s); }, 0.0, 3.0 / d.z);
      return bisect([&](double s) { return !dark_exact(p0 + dir * s); }, 0.0, 3.0 / d.z);
    };
    const std::vector<Edge> edges = {
        {"along +, outer", edge(along, true), x_plus(elevation + alpha)},
        {"along -, outer", -edge(-along, true), x_minus(elevation - alpha)},
        {"along +, umbra", edge(along, false), x_plus(elevation - alpha)},
        {"along -, umbra", -edge(-along, false), x_minus(elevation + alpha)},
        {"across +, outer", edge(across, true), edge_exact(across, true)},
        {"across -, outer", -edge(-across, true), -edge_exact(-across, true)},
        {"across +, umbra", edge(across, false), edge_exact(across, false)},
        {"across -, umbra", -edge(-across, false), -edge_exact(-across, false)},
    };
    // The penumbra's width along the sun sets the scale of the tolerance: the samples
    // reach to within ~1% of the disk's rim.
    const double width = x_plus(elevation + alpha) - x_plus(elevation - alpha);
    for (const Edge& e : edges) {
      std::cout << "[ measured ] alpha " << alpha_deg << " deg, " << e.name << " edge at " << e.got
                << " from p0 (exact " << e.exact << ")\n";
      EXPECT_NEAR(e.got, e.exact, 0.02 * width) << e.name;
    }
    // The along-axis closed forms agree with the exact cap test too.
    EXPECT_NEAR(edge_exact(along, true), x_plus(elevation + alpha), 1e-9);
    EXPECT_NEAR(-edge_exact(-along, false), x_minus(elevation + alpha), 1e-9);
    const double outer_mid = 0.5 * (edges[0].got + edges[1].got);
    const double umbra_mid = 0.5 * (edges[2].got + edges[3].got);
    const double first = kR * alpha * std::cos(elevation) / std::pow(std::sin(elevation), 2);
    const double second =
        -hh * alpha * alpha * std::cos(elevation) / std::pow(std::sin(elevation), 3);
    std::cout << "[ measured ] alpha " << alpha_deg << " deg: outer-edge centre " << outer_mid
              << " (~" << -first + second << "), umbra centre " << umbra_mid << " (~"
              << first + second << "), across centres " << 0.5 * (edges[4].got + edges[5].got)
              << ", " << 0.5 * (edges[6].got + edges[7].got) << " (0)\n";
    EXPECT_NEAR(0.5 * (edges[4].got + edges[5].got), 0.0, 0.01 * width);
    EXPECT_NEAR(0.5 * (edges[6].got + edges[7].got), 0.0, 0.01 * width);
  }
}

TEST(ShadowCatcher, PartialShadowMatchesBruteForce) {
  struct Case {
    const char* name;
    OcclusionFn occ;
    Vec3 p, n;
    DiskLight sun;
  };
  SimpleScene box_scene;
  box_scene.boxes.push_back({Vec3(-1, -1, 2), Vec3(0, 1, 3)});
  const double a = degrees(2);
  const std::vector<Case> cases = {
      {"sphere, sun up, penumbra", sphere_above(), Vec3(kR / std::cos(a), 0, kFloor), Vec3(0, 0, 1),
       make_sun(Vec3(0, 0, 1), a)},
      {"box edge, large oblique sun, tilted normal", make_occlusion(box_scene), Vec3(0.6, 0.1, 0),
       Vec3(0.5, 0.1, 1).normalized(), make_sun(Vec3(-0.3, 0, 1), degrees(12))},
  };
  for (const Case& c : cases) {
    const double v = sun_visibility(c.p, c.n, c.sun, c.occ, 1024, 9);
    // Brute force: 10^6 independent uniform cone samples, the same cosine-weighted ratio.
    Pcg32 rng(2024, 1);
    double sw = 0, sv = 0;
    for (int i = 0; i < 1000000; ++i) {
      const Vec3 w = sample_uniform_cone(c.sun.direction, c.sun.extent,
                                         Vec2(rng.next_double(), rng.next_double()));
      const double cw = std::max(0.0, c.n.dot(w));
      sw += cw;
      if (!c.occ(c.p, w, kInf)) sv += cw;
    }
    const double ref = sv / sw;
    std::cout << "[ measured ] " << c.name << ": V = " << v
              << " with 1024 Sobol samples, brute force " << ref << " with 10^6\n";
    EXPECT_GT(ref, 0.2);
    EXPECT_LT(ref, 0.8);
    // 1024 scrambled Sobol points on a disk cut by a smooth edge: error ~1e-3; the brute force
    // has a standard error of ~5e-4.
    EXPECT_NEAR(v, ref, 0.005);
  }
}

// ---------------------------------------------------------------------------------------
// Environment occlusion

TEST(ShadowCatcher, EnvironmentOcclusionOfASphereIsItsFormFactor) {
  // Constant L = 1: E_unoccluded = pi, and a sphere at distance D on the normal blocks
  // pi sin^2(asin(R/D)) = pi (R/D)^2 (the cosine-weighted solid angle of the sphere): the
  // ratio E_occ / E_unocc is 1 - (R/D)^2.
  const EnvMap white = constant_map(64, 32, Rgb(1, 1, 1));
  const EnvSampler sampler(white);
  for (const Vec3& n_in : {Vec3(0, 0, 1), Vec3(1, 2, 3), Vec3(-1, 0, 0)}) {
    const Vec3 n = n_in.normalized();
    for (double dist : {1.5, 3.0}) {
      const Vec3 p(0.2, 0.1, -0.3);
      SimpleScene scene;
      scene.spheres.push_back({p + n * dist, kR});
      const OcclusionFn occ = make_occlusion(scene);
      const EnvIrradiance e = environment_irradiance(p, n, white, sampler, occ, kInf, 4096, 3);
      const double ratio = e.occluded.x / e.unoccluded.x;
      const double exact = 1.0 - (kR / dist) * (kR / dist);
      std::cout << "[ measured ] n " << n << ", D = " << dist << ": E_unocc " << e.unoccluded.x
                << " (pi), ratio " << ratio << " (1 - (R/D)^2 = " << exact << ")\n";
      EXPECT_NEAR(e.unoccluded.x, kPi, 0.01 * kPi);
      EXPECT_NEAR(ratio, exact, 0.005);
      // The occlusion distance: rays blocked at t_near <= sqrt(D^2 - R^2) (the tangent length)
      // at most, at D - R at least. Any distance past the tangent length changes nothing, any
      // below D - R hides the sphere.
      const double tangent = std::sqrt(dist * dist - kR * kR);
      const EnvIrradiance far =
          environment_irradiance(p, n, white, sampler, occ, tangent + 1e-6, 4096, 3);
      EXPECT_EQ(far.occluded, e.occluded);
      const EnvIrradiance near =
          environment_irradiance(p, n, white, sampler, occ, dist - kR - 1e-6, 4096, 3);
      EXPECT_EQ(near.occluded, near.unoccluded);
    }
  }
}

TEST(ShadowCatcher, EnvironmentOcclusionIsWeightedByTheMap) {
  // L = 1 on the half x > 0 of the sphere, 0 elsewhere (column boundaries of a 64-wide map
  // fall on x = 0 exactly). Normal +Z: E_unocc = pi/2. A sphere seen at gamma = 45 deg from
  // the normal toward +X, angular radius beta = asin(R/D), lies entirely in the bright half
  // and above the horizon, where its cosine-weighted solid angle is pi sin^2(beta) cos(gamma):
  //   ratio = 1 - 2 sin^2(beta) cos(gamma)    (uniform AO would give 1 - sin^2 beta cos gamma).
  // Mirrored to -X it only hides black sky: ratio exactly 1.
  EnvMap half(64, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x)
      half.set(x, y, half.texel_direction(x, y).x > 0 ? Rgb(1, 1, 1) : Rgb(0, 0, 0));
  const EnvSampler sampler(half);
  const Vec3 p(0, 0, 0), n(0, 0, 1);
  const double dist = 3.0, gamma = degrees(45);
  const double beta = std::asin(kR / dist);
  for (double side : {1.0, -1.0}) {
    SimpleScene scene;
    scene.spheres.push_back({Vec3(side * std::sin(gamma), 0, std::cos(gamma)) * dist, kR});
    const EnvIrradiance e =
        environment_irradiance(p, n, half, sampler, make_occlusion(scene), kInf, 4096, 5);
    const double ratio = e.occluded.x / e.unoccluded.x;
    const double exact =
        side > 0 ? 1.0 - 2.0 * std::sin(beta) * std::sin(beta) * std::cos(gamma) : 1.0;
    std::cout << "[ measured ] half-bright map, sphere toward " << (side > 0 ? "+X" : "-X")
              << ": E_unocc " << e.unoccluded.x << " (pi/2), ratio " << ratio << " (exact " << exact
              << ")\n";
    EXPECT_NEAR(e.unoccluded.x, 0.5 * kPi, 0.005 * kPi);
    if (side > 0) {
      EXPECT_NEAR(ratio, exact, 0.005);
    } else {
      EXPECT_EQ(ratio, 1.0);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Ratio maps

ShadowCatcher small_catcher(std::uint32_t seed) {
  CatcherSettings settings;
  settings.sun_samples = 16;
  settings.env_samples = 16;
  settings.seed = seed;
  return ShadowCatcher(horizontal_plane(kFloor), make_sun(Vec3(0.3, 0.2, 1), degrees(3)),
                       make_sky(32, 16), sphere_above(), settings);
}

TEST(ShadowCatcher, RatioMapIsDeterministicAndMatchesEvaluate) {
  const ShadowCatcher catcher = small_catcher(42);
  PlaneGrid grid{Vec3(-4, -4, kFloor + 0.25), Vec3(8, 0, 0), Vec3(0, 8, 0), 24, 20};
  std::vector<double> reported;
  const ProgressFn progress = [&](double f) {
    reported.push_back(f);
    return true;
  };
  const std::vector<Rgb> a = ratio_map(catcher, grid, progress);
  const std::vector<Rgb> b = ratio_map(catcher, grid);
  ASSERT_EQ(a.size(), 24u * 20u);
  EXPECT_EQ(a, b);
  ASSERT_FALSE(reported.empty());
  EXPECT_EQ(reported.back(), 1.0);
  const std::vector<Vec3> points = grid_points(grid);
  double darkest = 1;
  for (std::size_t i = 0; i < points.size(); i += 37) {
    // The grid's points were 0.25 above the plane; evaluate projects them onto it.
    EXPECT_EQ(a[i], catcher.ratio(points[i] - Vec3(0, 0, 0.25), point_seed(42, i)));
  }
  for (const Rgb& r : a) darkest = std::min(darkest, static_cast<double>(r.x));
  EXPECT_LT(darkest, 0.5);  // the sphere's shadow is in the grid
  // Another base seed changes the samples.
  EXPECT_NE(ratio_map(small_catcher(43), grid), a);
}

TEST(ShadowCatcher, RatioMapCancels) {
  const ShadowCatcher catcher = small_catcher(1);
  PlaneGrid grid{Vec3(-4, -4, kFloor), Vec3(8, 0, 0), Vec3(0, 8, 0), 64, 64};
  std::atomic<int> calls{0};
  const ProgressFn cancel = [&](double) { return ++calls < 3; };
  try {
    ratio_map(catcher, grid, cancel);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
  EXPECT_GE(calls.load(), 3);
}

TEST(ShadowCatcher, CameraRatioImage) {
  const ShadowCatcher catcher = small_catcher(7);
  CatcherCamera cam;
  cam.position = Vec3(-8, 0, kFloor + 2);
  cam.forward = Vec3(1, 0, -0.15);
  cam.width = 33;
  cam.height = 25;
  const std::vector<Rgb> img = ratio_map(catcher, cam);
  ASSERT_EQ(img.size(), 33u * 25u);
  // Pixels looking above the horizon never meet the plane: ratio 1.
  for (int y = 0; y < 25; ++y) {
    for (int x = 0; x < 33; ++x) {
      const Vec3 r = camera_ray(cam, x + 0.5, y + 0.5);
      if (r.z >= 0) {
        EXPECT_EQ(img[static_cast<std::size_t>(y) * 33 + x], Rgb(1, 1, 1));
      }
    }
  }
  const Rgb bg(0.5f, 0.25f, 2.0f), ratio(0.5f, 1.0f, 0.25f);
  EXPECT_EQ(composite_over_background(bg, ratio), Rgb(0.25f, 0.25f, 0.5f));
}

// ---------------------------------------------------------------------------------------
// The floor overlay

std::vector<int> horizon_rows(const std::vector<std::uint8_t>& bits, int w, int h, int x) {
  std::vector<int> rows;
  for (int y = 0; y < h; ++y)
    if (bits[static_cast<std::size_t>(y) * w + x] & kOverlayHorizon) rows.push_back(y);
  return rows;
}

TEST(ShadowCatcher, OverlayHorizonOfALevelCameraIsTheMiddleRow) {
  for (int height : {101, 100}) {
    for (double yaw : {0.0, 0.7, -2.0}) {
      CatcherCamera cam;
      cam.position = Vec3(1, 2, 1.7);  // at height h = 1.7 above the floor z = 0
      cam.forward = Vec3(std::cos(yaw), std::sin(yaw), 0);
      cam.width = 64;
      cam.height = height;
      cam.vertical_fov = degrees(60);
      const std::vector<std::uint8_t> bits = floor_overlay(cam, horizontal_plane(0.0));
      for (int x = 0; x < cam.width; ++x) {
        const std::vector<int> rows = horizon_rows(bits, cam.width, height, x);
        ASSERT_EQ(rows.size(), 1u) << "column " << x;
        if (height % 2 == 1) {
          EXPECT_EQ(rows[0], height / 2);
        } else {
          // The horizon runs between rows h/2 - 1 and h/2: one of them carries it.
          EXPECT_TRUE(rows[0] == height / 2 - 1 || rows[0] == height / 2) << rows[0];
        }
      }
      // Below the horizon is floor, above it is not.
      EXPECT_TRUE(bits[static_cast<std::size_t>(height - 1) * 64] & kOverlayFloor);
      EXPECT_FALSE(bits[0] & kOverlayFloor);
      // The far floor right under the horizon is too dense for lines.
      EXPECT_FALSE(bits[static_cast<std::size_t>(height / 2 + 2) * 64 + 5] & kOverlayGrid);
    }
  }
}

TEST(ShadowCatcher, OverlayHorizonOfAPitchedCamera) {
  // Pitched down by theta: the horizon ray has up-coordinate tan theta, so it crosses the
  // image at y = H/2 (1 - tan theta / tan(fov/2)) from the top.
  for (double pitch_deg : {5.0, 12.0, -20.0}) {
    const double pitch = degrees(pitch_deg);
    CatcherCamera cam;
    cam.position = Vec3(0, 0, 3);
    cam.forward = Vec3(std::cos(pitch), 0, -std::sin(pitch));
    cam.width = 40;
    cam.height = 90;
    cam.vertical_fov = degrees(70);
    const double y_line =
        0.5 * cam.height * (1 - std::tan(pitch) / std::tan(0.5 * cam.vertical_fov));
    const std::vector<std::uint8_t> bits = floor_overlay(cam, horizontal_plane(0.0));
    const std::vector<int> rows = horizon_rows(bits, cam.width, cam.height, 17);
    ASSERT_EQ(rows.size(), 1u);
    std::cout << "[ measured ] pitch " << pitch_deg << " deg: horizon row " << rows[0]
              << ", line at y = " << y_line << "\n";
    EXPECT_LE(std::abs(rows[0] + 0.5 - y_line), 0.5);
  }
}

TEST(ShadowCatcher, OverlayGridSeenFromAbove) {
  // Looking straight down from 5 above the floor with a 90 deg fov: the pixel centre x maps
  // to X = (2 (x + 0.5) / W - 1) * 5 (the camera's right is +X, its up +Y), one pixel is
  // 10 / W wide, and a pixel is on a line if it is within half a pixel of X or Y = k.
  CatcherCamera cam;
  cam.position = Vec3(0, 0, 5.25);
  cam.forward = Vec3(0, 0, -1);
  cam.up = Vec3(0, 1, 0);
  cam.vertical_fov = degrees(90);
  cam.width = 101;
  cam.height = 101;
  FloorOverlaySettings settings;
  settings.grid_spacing = 1.0;
  const std::vector<std::uint8_t> bits = floor_overlay(cam, horizontal_plane(0.25), settings);
  const double pixel = 10.0 / cam.width;
  int on = 0, checked = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const double X = (2.0 * (x + 0.5) / cam.width - 1.0) * 5.0;
      const double Y = (1.0 - 2.0 * (y + 0.5) / cam.height) * 5.0;
      const double du = std::abs(X - std::round(X)) / pixel,
                   dv = std::abs(Y - std::round(Y)) / pixel;
      const std::uint8_t b = bits[static_cast<std::size_t>(y) * cam.width + x];
      EXPECT_TRUE(b & kOverlayFloor);
      EXPECT_FALSE(b & kOverlayHorizon);
      if (std::abs(du - 0.5) < 1e-6 || std::abs(dv - 0.5) < 1e-6) continue;  // on the rule's edge
      const bool expected = du < 0.5 || dv < 0.5;
      EXPECT_EQ(static_cast<bool>(b & kOverlayGrid), expected) << x << " " << y;
      on += expected;
      ++checked;
    }
  }
  std::cout << "[ measured ] top view: " << on << " of " << checked << " pixels on grid lines\n";
  // Lines X, Y = -4 .. 4 over the 99 rows / columns not on the rule's edge (the lines at +-5
  // fall exactly half a pixel outside the outermost centres): 2 * 9 * 99 - 9 * 9.
  EXPECT_EQ(on, 2 * 9 * 99 - 81);
}

TEST(ShadowCatcher, OverlayRejectsBadInput) {
  CatcherCamera cam;
  cam.width = 8;
  cam.height = 8;
  auto expect_invalid = [](const std::function<void()>& f) {
    try {
      f();
      ADD_FAILURE() << "no throw";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    }
  };
  CatcherCamera parallel = cam;
  parallel.up = Vec3(2, 0, 0);
  expect_invalid([&] { floor_overlay(parallel, horizontal_plane(0)); });
  CatcherCamera no_size = cam;
  no_size.width = 0;
  expect_invalid([&] { floor_overlay(no_size, horizontal_plane(0)); });
  CatcherCamera wide = cam;
  wide.vertical_fov = kPi;
  expect_invalid([&] { floor_overlay(wide, horizontal_plane(0)); });
  FloorOverlaySettings s;
  s.grid_spacing = 0;
  expect_invalid([&] { floor_overlay(cam, horizontal_plane(0), s); });
  expect_invalid([&] { floor_overlay(cam, CatcherPlane{Vec3(0, 0, 0), Vec3(0, 0, 0)}); });
  expect_invalid([&] {
    CatcherSettings bad;
    bad.occlusion_distance = 0;
    ShadowCatcher(horizontal_plane(0), make_sun(Vec3(0, 0, 1), 0.01), EnvMap(), sphere_above(),
                  bad);
  });
}

}  // namespace
}  // namespace ibl
