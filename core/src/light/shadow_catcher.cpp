#include "ibl/shadow_catcher.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "ibl/error.h"
#include "prefilter/pyramid.h"
#include "prefilter/spots.h"
#include "prefilter/zonal.h"
#include "sphere/cap_moment.h"
#include "sphere/frame.h"
#include "sphere/sampling.h"
#include "sphere/sequence.h"

namespace ibl {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void invalid(const std::string& message) {
  throw Error(ErrorCode::kInvalidArgument, message);
}

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void require_finite(const Vec3& v, const char* what) {
  if (!finite(v)) invalid(std::string(what) + " must be finite");
}

Vec3 unit(const Vec3& v, const char* what) {
  const double len = v.length();
  if (!finite(v) || !(len > 0.0) || !std::isfinite(len)) {
    invalid(std::string(what) + " must be a finite non-zero vector");
  }
  return v / len;
}

void require_samples(int samples, const char* what) {
  if (samples < 1) invalid(std::string(what) + " must be >= 1");
}

void require_occlusion(const OcclusionFn& fn, const char* what) {
  if (!fn) invalid(std::string(what) + ": the OcclusionFn is empty");
}

// Seeds of the independent sample sets of one point, from its seed: a different Owen
// scramble for each (sobol_2d's randomisations with different seeds are independent).
std::uint32_t sub_seed(std::uint32_t seed, std::uint32_t stream) {
  return point_seed(seed, 0x100000000ULL + stream);
}

constexpr std::uint32_t kStreamSun = 1, kStreamEnv = 2, kStreamCosine = 3;

// The two sums of the sun estimator (shadow_catcher.h): sum_i max(0, n.w_i) and
// sum_i max(0, n.w_i) vis(w_i), over `count` samples (count = 1 for a point sun).
struct SunSums {
  double weight = 0;
  double visible = 0;
  int count = 0;
};

SunSums sun_sums(const Vec3& p, const Vec3& n, const Vec3& dir, double extent,
                 const OcclusionFn& occluded, int samples, std::uint32_t seed) {
  SunSums s;
  if (extent <= 0.0) {
    // A point sun: every cone sample would be the axis itself.
    s.count = 1;
    const double w = std::max(0.0, n.dot(dir));
    s.weight = w;
    if (w > 0.0 && !occluded(p, dir, kInf)) s.visible = w;
    return s;
  }
  s.count = samples;
  for (int i = 0; i < samples; ++i) {
    const Vec3 w_i =
        sample_uniform_cone(dir, extent, sobol_2d(static_cast<std::uint32_t>(i), seed));
    const double w = std::max(0.0, n.dot(w_i));
    if (w <= 0.0) continue;  // no contribution either way: skip the ray
    s.weight += w;
    if (!occluded(p, w_i, kInf)) s.visible += w;
  }
  return s;
}

// V from the sums; 1 when no part of the disk is above the surface (nothing to shadow).
double visibility_of(const SunSums& s) { return s.weight > 0.0 ? s.visible / s.weight : 1.0; }

void check_sun(const DiskLight& sun, const char* what) {
  if (!std::isfinite(sun.extent) || sun.extent < 0.0 || sun.extent > 2.0) {
    invalid(std::string(what) + ": the sun's extent must lie in [0, 2]");
  }
}

}  // namespace

std::uint32_t point_seed(std::uint32_t base, std::uint64_t index) {
  // The splitmix64 output function (Steele, Lea, Flood 2014, "Fast Splittable Pseudorandom
  // Number Generators"): a bijective 64-bit mixer, so distinct (base, index) pairs of one base
  // never share an input and neighbouring indices get unrelated seeds.
  std::uint64_t z =
      index + ((static_cast<std::uint64_t>(base) << 32) | base) * 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<std::uint32_t>(z >> 32);
}

double sun_visibility(const Vec3& p, const Vec3& n, const DiskLight& sun,
                      const OcclusionFn& occluded, int samples, std::uint32_t seed) {
  require_finite(p, "sun_visibility: p");
  const Vec3 normal = unit(n, "sun_visibility: n");
  const Vec3 dir = unit(sun.direction, "sun_visibility: sun direction");
  check_sun(sun, "sun_visibility");
  require_samples(samples, "sun_visibility: samples");
  require_occlusion(occluded, "sun_visibility");
  return visibility_of(sun_sums(p, normal, dir, sun.extent, occluded, samples, seed));
}

CatcherPlane horizontal_plane(double height) {
  if (!std::isfinite(height)) invalid("horizontal_plane: height must be finite");
  return CatcherPlane{Vec3(0, 0, height), Vec3(0, 0, 1)};
}

EnvIrradiance environment_irradiance(const Vec3& p, const Vec3& n, const EnvMap& map,
                                     const EnvSampler& sampler, const OcclusionFn& occluded,
                                     double max_distance, int samples, std::uint32_t seed) {
  require_finite(p, "environment_irradiance: p");
  const Vec3 normal = unit(n, "environment_irradiance: n");
  require_samples(samples, "environment_irradiance: samples");
  require_occlusion(occluded, "environment_irradiance");
  if (!(max_distance > 0.0)) invalid("environment_irradiance: max_distance must be > 0");
  EnvIrradiance out;
  if (map.empty()) return out;

  // Accumulate in double: the two sums must stay bitwise equal when nothing is blocked.
  double un[3] = {0, 0, 0}, oc[3] = {0, 0, 0};
  const double big_n = static_cast<double>(samples);
  // One balance-heuristic term: f / (N p_e + N p_c) with f = L cos [vis].
  // The sampler's texel is the one lookup_nearest reads (same map, same conversion); reading
  // it directly saves a direction conversion per sample, the bulk of the cost.
  const bool same_grid = sampler.width() == map.width() && sampler.height() == map.height();
  auto add = [&](const Vec3& w, double cos_theta, double pdf_env, int tx, int ty) {
    const Rgb radiance = same_grid && tx >= 0 ? map.at(tx, ty) : map.lookup_nearest(w);
    if (radiance.x == 0.0f && radiance.y == 0.0f && radiance.z == 0.0f) return;
    const double denom = big_n * (pdf_env + pdf_cosine_hemisphere(cos_theta));
    if (!(denom > 0.0)) return;
    const double weight = cos_theta / denom;
    const double c[3] = {radiance.x * weight, radiance.y * weight, radiance.z * weight};
    for (int k = 0; k < 3; ++k) un[k] += c[k];
    if (!occluded(p, w, max_distance)) {
      for (int k = 0; k < 3; ++k) oc[k] += c[k];
    }
  };
  const std::uint32_t seed_env = sub_seed(seed, kStreamEnv);
  const std::uint32_t seed_cos = sub_seed(seed, kStreamCosine);
  for (int i = 0; i < samples; ++i) {
    // Strategy e: the map's luminance. Directions below the plane carry no irradiance.
    const DirectionSample s = sampler.sample(sobol_2d(static_cast<std::uint32_t>(i), seed_env));
    const double cos_e = normal.dot(s.direction);
    if (cos_e > 0.0) add(s.direction, cos_e, s.pdf, s.texel_x, s.texel_y);
    // Strategy c: the cosine lobe.
    const Vec3 w =
        sample_cosine_hemisphere(normal, sobol_2d(static_cast<std::uint32_t>(i), seed_cos));
    const double cos_c = normal.dot(w);
    if (cos_c > 0.0) {
      int tx, ty;
      const double pdf_env = sampler.pdf(w, &tx, &ty);
      add(w, cos_c, pdf_env, tx, ty);
    }
  }
  out.unoccluded =
      Rgb(static_cast<float>(un[0]), static_cast<float>(un[1]), static_cast<float>(un[2]));
  out.occluded =
      Rgb(static_cast<float>(oc[0]), static_cast<float>(oc[1]), static_cast<float>(oc[2]));
  return out;
}

std::shared_ptr<const ShadowCatcher::Sky> ShadowCatcher::make_sky(EnvMap residual, const Vec3& plane_normal,
                                                                 bool closed_form_tables) {
  auto sky = std::make_shared<Sky>(std::move(residual));
  sky->normal = unit(plane_normal, "ShadowCatcher: plane normal");
  sky->closed_form_tables = closed_form_tables;
  const EnvMap& r = sky->residual;
  if (!closed_form_tables || r.empty()) return sky;
  // The unoccluded sky at the plane's normal, by the texel sum (the same everywhere on it).
  double e[3] = {0, 0, 0};
  for (int y = 0; y < r.height(); ++y) {
    const double omega = r.texel_solid_angle(y);
    for (int x = 0; x < r.width(); ++x) {
      const double c = sky->normal.dot(r.texel_direction(x, y));
      if (c <= 0.0) continue;
      const Rgb l = r.at(x, y);
      for (int k = 0; k < 3; ++k) e[k] += l[k] * c * omega;
    }
  }
  sky->unoccluded = Rgb(static_cast<float>(e[0]), static_cast<float>(e[1]), static_cast<float>(e[2]));
  // The spots: what texels over 32x the mean luminance hold above that level, the 512
  // brightest (each cap visits all of them; more cost more than the rule itself). The
  // smooth rest keeps each spot texel at the level, so spots + smooth = residual.
  const SpotSplit split = find_spots(r, 512, 32.0);
  sky->smooth = r;
  to_spot_free(sky->smooth, split.spots);
  for (const Spot& s : split.spots) {
    sky->spots.push_back({r.texel_direction(s.x, s.y), s.excess * static_cast<float>(r.texel_solid_angle(s.y))});
  }
  if (sky->smooth.width() % 2 == 0 && sky->smooth.height() % 2 == 0) sky->levels = coarser_levels(sky->smooth, 4);
  return sky;
}

ShadowCatcher::ShadowCatcher(const CatcherPlane& plane, const DiskLight& sun, EnvMap residual,
                             OcclusionFn occluded, const CatcherSettings& settings,
                             SunBlockedMomentFn sun_closed_form, EnvBlockedCapsFn env_closed_form)
    : ShadowCatcher(plane, sun,
                    make_sky(std::move(residual), plane.normal, static_cast<bool>(env_closed_form)),
                    // Copied, not moved: the arguments' order is unspecified, and make_sky reads
                    // whether env_closed_form is set.
                    std::move(occluded), settings, sun_closed_form, env_closed_form) {}

ShadowCatcher::ShadowCatcher(const CatcherPlane& plane, const DiskLight& sun, std::shared_ptr<const Sky> sky,
                             OcclusionFn occluded, const CatcherSettings& settings,
                             SunBlockedMomentFn sun_closed_form, EnvBlockedCapsFn env_closed_form)
    : plane_{plane.point, unit(plane.normal, "ShadowCatcher: plane normal")},
      sun_(sun),
      sky_(std::move(sky)),
      occluded_(std::move(occluded)),
      settings_(settings),
      sun_closed_form_(std::move(sun_closed_form)),
      env_closed_form_(std::move(env_closed_form)) {
  require_finite(plane.point, "ShadowCatcher: plane point");
  if (!sky_) invalid("ShadowCatcher: no sky");
  if ((sky_->normal - plane_.normal).length() > 1e-12) {
    invalid("ShadowCatcher: the sky's tables were made for another plane normal");
  }
  if (env_closed_form_ && !sky_->closed_form_tables) {
    invalid("ShadowCatcher: env_closed_form needs a sky made with its tables");
  }
  sun_.direction = unit(sun.direction, "ShadowCatcher: sun direction");
  check_sun(sun_, "ShadowCatcher");
  if (!std::isfinite(sun.irradiance.x) || !std::isfinite(sun.irradiance.y) ||
      !std::isfinite(sun.irradiance.z)) {
    invalid("ShadowCatcher: the sun's irradiance must be finite");
  }
  require_occlusion(occluded_, "ShadowCatcher");
  require_samples(settings.sun_samples, "ShadowCatcher: sun_samples");
  require_samples(settings.env_samples, "ShadowCatcher: env_samples");
  if (!(settings.occlusion_distance > 0.0)) {
    invalid("ShadowCatcher: occlusion_distance must be > 0");
  }
}

Rgb ShadowCatcher::cap_irradiance(const Vec3& n, const std::vector<BlockedCap>& caps,
                                  const std::vector<double>& cos_half, std::size_t index) const {
  const BlockedCap& cap = caps[index];
  // Where caps overlap, the overlap belongs to the first of them: a direction in an earlier
  // cap is skipped here.
  const auto in_earlier = [&](const Vec3& w) {
    for (std::size_t j = 0; j < index; ++j) {
      if (w.dot(caps[j].axis) >= cos_half[j]) return true;
    }
    return false;
  };
  constexpr int kCapRings = 4, kCapAzimuths = 12;
  const double cos_b = cos_half[index];
  const double omega = kTwoPi * (1.0 - cos_b);
  if (!(omega > 0.0)) return Rgb(0, 0, 0);
  // The level whose texel is about the rule's spacing, sqrt(omega / points): finer levels
  // would alias between the points, coarser ones blur beyond the cap.
  const double spacing = std::sqrt(omega / (kCapRings * kCapAzimuths));
  double sum[3] = {0, 0, 0};
  for (const Sky::Spot& spot : sky_->spots) {
    if (spot.direction.dot(cap.axis) < cos_b || in_earlier(spot.direction)) continue;
    const double c = n.dot(spot.direction);
    if (c <= 0.0) continue;
    for (int k = 0; k < 3; ++k) sum[k] += spot.power[k] * c;
  }
  const EnvMap* map = &sky_->smooth;
  for (const EnvMap& level : sky_->levels) {
    if (kTwoPi / level.width() > spacing) break;
    map = &level;
  }
  static const GaussLegendreRule rule = gauss_legendre(kCapRings, 0.0, 1.0);
  // The azimuths' cosines and sines, the same for every cap (the rule is fixed): rings of
  // even and odd index, the odd ones turned by half a step.
  struct Azimuths {
    double c[2][kCapAzimuths], s[2][kCapAzimuths];
    Azimuths() {
      for (int odd = 0; odd < 2; ++odd)
        for (int j = 0; j < kCapAzimuths; ++j) {
          const double phi = kTwoPi * (j + 0.5 * odd) / kCapAzimuths;
          c[odd][j] = std::cos(phi);
          s[odd][j] = std::sin(phi);
        }
    }
  };
  static const Azimuths az;
  const Frame f = make_frame(cap.axis);
  for (int i = 0; i < kCapRings; ++i) {
    const double u = cos_b + (1.0 - cos_b) * rule.nodes[static_cast<std::size_t>(i)];
    const double sin_u = std::sqrt(std::max(0.0, 1.0 - u * u));
    const double w_ring = rule.weights[static_cast<std::size_t>(i)] * (1.0 - cos_b) * kTwoPi / kCapAzimuths;
    for (int j = 0; j < kCapAzimuths; ++j) {
      // Each ring turned by half a step from the last, so the points do not line up.
      const Vec3 w = f.to_world(Vec3(sin_u * az.c[i % 2][j], sin_u * az.s[i % 2][j], u));
      const double c = n.dot(w);
      if (c <= 0.0 || in_earlier(w)) continue;
      const Rgb l = map->lookup(w);
      for (int k = 0; k < 3; ++k) sum[k] += l[k] * c * w_ring;
    }
  }
  return Rgb(static_cast<float>(sum[0]), static_cast<float>(sum[1]), static_cast<float>(sum[2]));
}

bool ShadowCatcher::environment_closed_form(const Vec3& p_in, EnvIrradiance* env) const {
  if (!env_closed_form_ || sky_->residual.empty()) return false;
  const Vec3& n = plane_.normal;
  const Vec3 p = p_in - n * (p_in - plane_.point).dot(n);
  thread_local std::vector<BlockedCap> caps;
  thread_local std::vector<double> cos_half;
  caps.clear();
  if (!env_closed_form_(p, &caps)) return false;
  env->unoccluded = sky_->unoccluded;
  cos_half.clear();
  for (const BlockedCap& cap : caps) cos_half.push_back(std::cos(cap.half_angle));
  Rgb cut(0, 0, 0);
  for (std::size_t i = 0; i < caps.size(); ++i) cut += cap_irradiance(n, caps, cos_half, i);
  for (int k = 0; k < 3; ++k) env->occluded[k] = std::max(0.0f, env->unoccluded[k] - cut[k]);
  return true;
}

CatcherSample ShadowCatcher::evaluate(const Vec3& p_in, std::uint32_t seed, const EnvIrradiance* env_given) const {
  require_finite(p_in, "ShadowCatcher::evaluate: p");
  const Vec3& n = plane_.normal;
  const Vec3 p = p_in - n * (p_in - plane_.point).dot(n);
  CatcherSample out;

  const Rgb& e_sun = sun_.irradiance;
  double sun_un[3] = {0, 0, 0}, sun_oc[3] = {0, 0, 0};
  const double half_angle = std::acos(std::clamp(1.0 - sun_.extent, -1.0, 1.0));
  Vec3 blocked(0, 0, 0);
  const bool closed = (e_sun.x != 0.0f || e_sun.y != 0.0f || e_sun.z != 0.0f) && sun_.extent > 0.0 &&
                      sun_closed_form_ && n.dot(sun_.direction) > std::sin(half_angle) &&
                      sun_closed_form_(p, &blocked);
  if (closed) {
    const Vec3 disk = cap_moment(sun_.direction, half_angle);
    const double omega = kTwoPi * sun_.extent;
    const double c_sun = n.dot(disk) / omega;
    const double c_visible = std::clamp(n.dot(disk - blocked) / omega, 0.0, c_sun);
    out.sun_visibility = c_visible / c_sun;
    const double e[3] = {e_sun.x, e_sun.y, e_sun.z};
    for (int k = 0; k < 3; ++k) {
      sun_un[k] = e[k] * c_sun;
      sun_oc[k] = e[k] * c_visible;
    }
  } else if (e_sun.x != 0.0f || e_sun.y != 0.0f || e_sun.z != 0.0f) {
    const SunSums s = sun_sums(p, n, sun_.direction, sun_.extent, occluded_, settings_.sun_samples,
                               sub_seed(seed, kStreamSun));
    out.sun_visibility = visibility_of(s);
    // E_sun c_sun = E_sun sum w / N and E_sun c_sun V_sun = E_sun sum w vis / N: the same
    // products, so they are equal when the whole disk is visible.
    const double inv_count = 1.0 / s.count;
    const double e[3] = {e_sun.x, e_sun.y, e_sun.z};
    for (int k = 0; k < 3; ++k) {
      sun_un[k] = e[k] * (s.weight * inv_count);
      sun_oc[k] = e[k] * (s.visible * inv_count);
    }
  }
  out.sun_unoccluded = Rgb(static_cast<float>(sun_un[0]), static_cast<float>(sun_un[1]),
                           static_cast<float>(sun_un[2]));

  EnvIrradiance env;
  if (env_given) {
    env = *env_given;
  } else if (!environment_closed_form(p, &env)) {
    env = environment_irradiance(p, n, sky_->residual, sky_->sampler, occluded_, settings_.occlusion_distance,
                                 settings_.env_samples, seed);
  }
  out.env_unoccluded = env.unoccluded;
  out.env_occluded = env.occluded;

  const double env_un[3] = {env.unoccluded.x, env.unoccluded.y, env.unoccluded.z};
  const double env_oc[3] = {env.occluded.x, env.occluded.y, env.occluded.z};
  float ratio[3];
  for (int k = 0; k < 3; ++k) {
    const double without = sun_un[k] + env_un[k];
    const double with = sun_oc[k] + env_oc[k];
    ratio[k] = without > 0.0 ? static_cast<float>(with / without) : 1.0f;
  }
  out.ratio = Rgb(ratio[0], ratio[1], ratio[2]);
  return out;
}

namespace {

// Runs the catcher over `count` items in parallel; point_of(i, &p) says whether item i has
// a plane point (items without one keep ratio 1). Item i always uses the seed
// point_seed(settings.seed, i), so the result does not depend on the scheduling.
template <typename PointOf>
std::vector<Rgb> parallel_ratio(const ShadowCatcher& catcher, std::size_t count,
                                const PointOf& point_of, const ProgressFn& progress) {
  std::vector<Rgb> out(count, Rgb(1, 1, 1));
  ProgressTracker tracker(progress, static_cast<long long>(count));
  const std::uint32_t base = catcher.settings().seed;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        if (tracker.cancelled()) return;
                        Vec3 p;
                        if (point_of(i, &p)) out[i] = catcher.ratio(p, point_seed(base, i));
                        if (!tracker.advance()) return;
                      }
                    });
  tracker.throw_if_cancelled();
  tracker.finish();
  return out;
}

// The camera's frame and the image-space derivatives of its rays (see camera_ray).
struct CameraBasis {
  Vec3 forward, right, up;
  double tan_half = 0, aspect = 1;
  Vec3 d_dx, d_dy;  // dr/dx and dr/dy per pixel
  Vec3 ray(double x, double y, double w, double h) const {
    return forward + right * ((2.0 * x / w - 1.0) * aspect * tan_half) +
           up * ((1.0 - 2.0 * y / h) * tan_half);
  }
};

CameraBasis camera_basis(const CatcherCamera& c) {
  require_finite(c.position, "camera position");
  if (c.width < 1 || c.height < 1) invalid("camera: width and height must be >= 1");
  if (!(c.vertical_fov > 0.0) || !(c.vertical_fov < kPi)) {
    invalid("camera: vertical_fov must lie in (0, pi) radians");
  }
  CameraBasis b;
  b.forward = unit(c.forward, "camera forward");
  const Vec3 up = unit(c.up, "camera up");
  const Vec3 side = b.forward.cross(up);
  if (!(side.length() > 1e-9)) invalid("camera: up must not be parallel to forward");
  b.right = side / side.length();
  b.up = b.right.cross(b.forward);
  b.tan_half = std::tan(0.5 * c.vertical_fov);
  b.aspect = static_cast<double>(c.width) / c.height;
  b.d_dx = b.right * (2.0 * b.aspect * b.tan_half / c.width);
  b.d_dy = b.up * (-2.0 * b.tan_half / c.height);
  return b;
}

// Where the ray from `origin` along r meets the plane in front (t > 0).
bool hit_plane(const Vec3& origin, const Vec3& r, const Vec3& point, const Vec3& n, double* t) {
  const double denom = r.dot(n);
  if (denom == 0.0) return false;
  *t = (point - origin).dot(n) / denom;
  return *t > 0.0 && std::isfinite(*t);
}

}  // namespace

std::vector<Rgb> ratio_map(const ShadowCatcher& catcher, const std::vector<Vec3>& points,
                           const ProgressFn& progress) {
  for (const Vec3& p : points) require_finite(p, "ratio_map: every point");
  return parallel_ratio(
      catcher, points.size(),
      [&](std::size_t i, Vec3* p) {
        *p = points[i];
        return true;
      },
      progress);
}

std::vector<Vec3> grid_points(const PlaneGrid& grid) {
  if (grid.width < 1 || grid.height < 1) invalid("PlaneGrid: width and height must be >= 1");
  require_finite(grid.corner, "PlaneGrid corner");
  require_finite(grid.edge_u, "PlaneGrid edge_u");
  require_finite(grid.edge_v, "PlaneGrid edge_v");
  std::vector<Vec3> points;
  points.reserve(static_cast<std::size_t>(grid.width) * grid.height);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      points.push_back(grid.corner + grid.edge_u * ((x + 0.5) / grid.width) +
                       grid.edge_v * ((y + 0.5) / grid.height));
    }
  }
  return points;
}

std::vector<Rgb> ratio_map(const ShadowCatcher& catcher, const PlaneGrid& grid,
                           const ProgressFn& progress) {
  return ratio_map(catcher, grid_points(grid), progress);
}

Vec3 camera_ray(const CatcherCamera& camera, double x, double y) {
  return camera_basis(camera).ray(x, y, camera.width, camera.height);
}

std::vector<Rgb> ratio_map(const ShadowCatcher& catcher, const CatcherCamera& camera,
                           const ProgressFn& progress) {
  const CameraBasis basis = camera_basis(camera);
  const CatcherPlane& plane = catcher.plane();
  const int w = camera.width;
  const std::size_t count = static_cast<std::size_t>(w) * camera.height;
  return parallel_ratio(
      catcher, count,
      [&](std::size_t i, Vec3* p) {
        const int x = static_cast<int>(i % static_cast<std::size_t>(w));
        const int y = static_cast<int>(i / static_cast<std::size_t>(w));
        const Vec3 r = basis.ray(x + 0.5, y + 0.5, w, camera.height);
        double t = 0;
        if (!hit_plane(camera.position, r, plane.point, plane.normal, &t)) return false;
        *p = camera.position + r * t;
        return true;
      },
      progress);
}

std::vector<std::uint8_t> floor_overlay(const CatcherCamera& camera, const CatcherPlane& plane,
                                        const FloorOverlaySettings& settings) {
  const CameraBasis basis = camera_basis(camera);
  require_finite(plane.point, "floor_overlay: plane point");
  const Vec3 n = unit(plane.normal, "floor_overlay: plane normal");
  if (!(settings.grid_spacing > 0.0) || !std::isfinite(settings.grid_spacing)) {
    invalid("floor_overlay: grid_spacing must be finite and > 0");
  }
  if (!(settings.line_width > 0.0) || !std::isfinite(settings.line_width)) {
    invalid("floor_overlay: line_width must be finite and > 0");
  }
  if (!(settings.min_line_gap >= 0.0)) invalid("floor_overlay: min_line_gap must be >= 0");

  const Frame frame = make_frame(n);
  const double inv_spacing = 1.0 / settings.grid_spacing;
  const double half = 0.5 * settings.line_width;
  const int w = camera.width, h = camera.height;
  const double wd = w, hd = h;

  // Values at pixel corners, one row of corners at a time (two rows live).
  struct Corner {
    double horizon = 0;  // r.n
    double gu = 0, gv = 0;
    bool on_plane = false;
  };
  auto corner_row = [&](int y, std::vector<Corner>* row) {
    for (int x = 0; x <= w; ++x) {
      Corner& c = (*row)[x];
      const Vec3 r = basis.ray(x, y, wd, hd);
      c.horizon = r.dot(n);
      double t = 0;
      c.on_plane = hit_plane(camera.position, r, plane.point, n, &t);
      if (c.on_plane) {
        const Vec3 offset = camera.position + r * t - plane.point;
        c.gu = offset.dot(frame.t) * inv_spacing;
        c.gv = offset.dot(frame.b) * inv_spacing;
      }
    }
  };
  // Whether some integer k (a grid line) lies in [min, max) of four corner values.
  auto crosses = [](double a, double b, double c, double d) {
    return std::ceil(std::min({a, b, c, d})) < std::max({a, b, c, d});
  };
  // The horizon is the one level h = 0.
  auto contains_zero = [](double a, double b, double c, double d) {
    return std::min({a, b, c, d}) <= 0.0 && 0.0 < std::max({a, b, c, d});
  };
  // The centre rule only widens lines: for line_width <= 1 every pixel whose centre is
  // within half a pixel of a line is one the line passes through.
  const bool wide = settings.line_width > 1.0;

  // h is affine in (x, y): its pixel gradient is the same everywhere.
  const double h_grad = std::hypot(basis.d_dx.dot(n), basis.d_dy.dot(n));
  const bool horizon_in_view = h_grad > 1e-12 * basis.d_dx.length();

  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h, 0);
  std::vector<Corner> top(static_cast<std::size_t>(w) + 1), bottom(top.size());
  corner_row(0, &top);
  for (int y = 0; y < h; ++y) {
    corner_row(y + 1, &bottom);
    for (int x = 0; x < w; ++x) {
      const Corner& c00 = top[x];
      const Corner& c10 = top[x + 1];
      const Corner& c01 = bottom[x];
      const Corner& c11 = bottom[x + 1];
      std::uint8_t bits = 0;
      const Vec3 r = basis.ray(x + 0.5, y + 0.5, wd, hd);
      double t = 0;
      if (hit_plane(camera.position, r, plane.point, n, &t)) bits |= kOverlayFloor;
      if (horizon_in_view && (contains_zero(c00.horizon, c10.horizon, c01.horizon, c11.horizon) ||
                              (wide && std::abs(r.dot(n)) / h_grad < half))) {
        bits |= kOverlayHorizon;
      }
      if (c00.on_plane && c10.on_plane && c01.on_plane && c11.on_plane) {
        for (int axis = 0; axis < 2; ++axis) {
          const double g00 = axis == 0 ? c00.gu : c00.gv, g10 = axis == 0 ? c10.gu : c10.gv;
          const double g01 = axis == 0 ? c01.gu : c01.gv, g11 = axis == 0 ? c11.gu : c11.gv;
          // Central differences over the pixel: the grid coordinate's gradient in pixels;
          // 1 / |grad| is the pixel distance between neighbouring lines.
          const double gx = 0.5 * ((g10 - g00) + (g11 - g01));
          const double gy = 0.5 * ((g01 - g00) + (g11 - g10));
          const double grad = std::hypot(gx, gy);
          if (!(grad > 0.0) || 1.0 / grad < settings.min_line_gap) continue;
          const double g = 0.25 * (g00 + g10 + g01 + g11);
          if (crosses(g00, g10, g01, g11) || (wide && std::abs(g - std::round(g)) / grad < half)) {
            bits |= kOverlayGrid;
          }
        }
      }
      out[static_cast<std::size_t>(y) * w + x] = bits;
    }
    std::swap(top, bottom);
  }
  return out;
}

}  // namespace ibl
