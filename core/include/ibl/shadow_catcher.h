// Sun shadows and the invisible shadow-catcher ground plane (DESIGN.md section 3): the plane
// is not rendered; it only darkens the background where objects block the sun or the sky:
//   ratio = E_with_objects / E_without      (1 where nothing occludes)
//   composited pixel = background * ratio   (Cycles' shadow catcher; Debevec 1998
//                                            differential rendering is the general form)
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <limits>
#include <vector>

#include "ibl/env_sampler.h"
#include "ibl/envmap.h"
#include "ibl/light.h"
#include "ibl/occlusion.h"
#include "ibl/progress.h"
#include "ibl/types.h"

namespace ibl {

// ---------------------------------------------------------------------------------------
// Sun visibility

// The cosine-weighted fraction of the sun's disk visible from p on a surface of normal n:
//   V = integral over the disk of max(0, n.w) vis(w) dw / integral of max(0, n.w) dw.
// Estimator: N directions w_i uniform in the cone (sample_uniform_cone, Global Illumination
// Compendium formula 34, pdf 1 / (2pi extent), the frame of Duff et al. 2017 so every sun
// direction works), driven by the Owen-scrambled Sobol points sobol_2d(i, seed) (stratified
// in every power-of-two prefix), and
//   V ~ sum_i max(0, n.w_i) vis(w_i) / sum_i max(0, n.w_i).
// The constant pdf cancels in the ratio, so an unoccluded point gives exactly 1 and a
// fully blocked one exactly 0 (the ratio estimator is consistent, with O(1/N) bias between).
// Rays run from p to infinity. A sun entirely below the surface's horizon (every weight 0)
// has nothing to shadow: V = 1. A point sun (extent 0) traces the one ray along its
// direction. n and sun.direction are normalised on use.
// Throws Error(kInvalidArgument) for samples < 1, an empty OcclusionFn, zero or non-finite
// p, n or direction, or an extent outside [0, 2].
double sun_visibility(const Vec3& p, const Vec3& n, const DiskLight& sun,
                      const OcclusionFn& occluded, int samples, std::uint32_t seed);

// ---------------------------------------------------------------------------------------
// The catcher plane

struct CatcherPlane {
  Vec3 point{0, 0, 0};   // any point on the plane
  Vec3 normal{0, 0, 1};  // the side objects stand on; normalised on use
};

// The default ground: horizontal at z = height, facing up.
CatcherPlane horizontal_plane(double height);

struct CatcherSettings {
  int sun_samples = 64;   // cone samples per point for the sun
  int env_samples = 256;  // samples per point of each of the two environment strategies
  // Environment rays longer than this count as unoccluded (the seed's floor: only nearby
  // objects darken the ground with sky light). The sun is always traced to infinity: a far
  // object still casts a sharp sun shadow.
  double occlusion_distance = std::numeric_limits<double>::infinity();
  std::uint32_t seed = 0;
};

// Environment irradiance at p, without and with the occluders (RGB, same samples for both).
struct EnvIrradiance {
  Rgb unoccluded{0, 0, 0};  // ~ E_env(n) = integral of L(w) max(0, n.w) dw
  Rgb occluded{0, 0, 0};    // ~ the same with vis(w) inside (blocked within max_distance)
};

// Both integrals of the residual map's radiance L (texel values, lookup_nearest, the
// piecewise-constant map the sampler's pdf describes) by multiple importance sampling of two
// strategies with N samples each (Veach 1997, section 9.2, balance heuristic):
//   strategy e: `sampler` (EnvSampler of `map`), pdf p_e(w) = pdf_uv / (2 pi^2 sin theta);
//   strategy c: cosine hemisphere around n, pdf p_c(w) = max(0, n.w) / pi.
// With f(w) = L(w) max(0, n.w) [vis(w)], the balance-heuristic estimator over all 2N samples
// w_k of both strategies is
//   F ~ sum_k f(w_k) / (N p_e(w_k) + N p_c(w_k)).
// The unoccluded and occluded sums use the same w_k, so they are bitwise equal when no ray
// is blocked. Points: sobol_2d with seeds derived from `seed`. An empty map gives zeros.
// vis(w) = !occluded(p, w, max_distance). Throws Error(kInvalidArgument) for samples < 1,
// an empty OcclusionFn, bad p or n, or max_distance not > 0 (NaN included).
EnvIrradiance environment_irradiance(const Vec3& p, const Vec3& n, const EnvMap& map,
                                     const EnvSampler& sampler, const OcclusionFn& occluded,
                                     double max_distance, int samples, std::uint32_t seed);

// Everything the catcher computes at one point, RGB.
struct CatcherSample {
  double sun_visibility = 1;    // V_sun as sun_visibility() defines it
  Rgb sun_unoccluded{0, 0, 0};  // E_sun * <max(0, n.w)> over the disk
  Rgb env_unoccluded{0, 0, 0};  // E_env_unoccluded
  Rgb env_occluded{0, 0, 0};    // E_env_occluded
  Rgb ratio{1, 1, 1};           // per channel, see ShadowCatcher
};

// The catcher for one sun + residual map + scene. The ratio at a point p of the plane, per
// RGB channel:
//   ratio = (E_sun c_sun V_sun + E_env_occluded) / (E_sun c_sun + E_env_unoccluded),
// with c_sun the mean of max(0, n.w) over the sun's disk (from the same cone samples as
// V_sun), the cos theta_sun of Cycles' formula: for a uniform disk of radiance
// L = E_sun / (2pi extent), E_sun c_sun is exactly the irradiance the disk gives,
// (n.d)(1 - extent/2) E_sun when it is above the horizon. A channel whose denominator is 0 (nothing
// lights it) has ratio 1. Nothing occluding gives exactly 1 in every channel.
// Where the part of the sun's disk that objects block is known in closed form (tracer.cpp:
// spheres, whose caps do not overlap each other on the disk): returns true and sets *blocked
// to its first moment, the integral of w over that part (sphere/cap_moment.h), for the point
// p of the plane (the catcher's frame); false leaves the point to the cone samples.
using SunBlockedMomentFn = std::function<bool(const Vec3& p, Vec3* blocked)>;

// Where the sky directions that objects block within occlusion_distance are known without
// rays (tracer.cpp: spheres above the plane): returns true and fills *caps with caps (unit
// axis, half-angle; the catcher's frame) whose union is exactly the blocked set at the point p
// of the plane (where they overlap, the overlap is counted once); false leaves the point to
// the samples.
struct BlockedCap {
  Vec3 axis;
  double half_angle = 0;
};
using EnvBlockedCapsFn = std::function<bool(const Vec3& p, std::vector<BlockedCap>* caps)>;

class ShadowCatcher {
 public:
  // Builds the EnvSampler of `residual` once. Throws Error(kInvalidArgument) for a bad plane
  // (zero or non-finite normal, non-finite point), sun, empty OcclusionFn or settings
  // (samples < 1, occlusion_distance not > 0).
  //
  // With `sun_closed_form`, a point whose sun disk lies wholly above the plane's horizon and
  // for which it returns true gets the sun's terms exactly, without samples: with M the
  // moments of the disk (cap_moment) and of its blocked part, and Omega = 2 pi extent,
  //   c_sun = n.M_disk / Omega,  c_sun V_sun = n.(M_disk - M_blocked) / Omega.
  //
  // With `env_closed_form`, a point for which it returns true gets the sky's terms without
  // rays or samples: E_env_unoccluded = the texel sum of L max(0, n.w) dw over the residual
  // (the same at every point of the plane: made once), and E_env_occluded = that minus, for
  // each cap, int L max(0, n.w) dw over the cap: the residual's spots (find_spots: what texels
  // over 32x its mean luminance hold above that level, at most 512) one by one at their texel centres, and
  // the rest by a fixed rule (Gauss-Legendre in cos theta about the axis, kCapRings rings of
  // kCapAzimuths points), read bilinearly from the level of its pyramid whose texels match
  // the rule's spacing ("split first, then fit": a rule through a spot would miss it or
  // weight it by a ring's area). Deterministic: no noise, and exactly 1 where no cap is given.
  ShadowCatcher(const CatcherPlane& plane, const DiskLight& sun, EnvMap residual,
                OcclusionFn occluded, const CatcherSettings& settings = {},
                SunBlockedMomentFn sun_closed_form = {}, EnvBlockedCapsFn env_closed_form = {});

  // What the catcher makes of its residual once: the EnvSampler, and for env_closed_form the
  // unoccluded sky at the plane's normal, the spots, the smooth rest and its levels. None of
  // it depends on the sun, the objects or where the environment is turned about the normal,
  // so catchers of the frames of a turntable share one (tracer.h, render_turntable).
  struct Sky {
    explicit Sky(EnvMap r) : residual(std::move(r)), sampler(residual) {}
    EnvMap residual;
    EnvSampler sampler;
    Vec3 normal{0, 0, 1};
    bool closed_form_tables = false;
    struct Spot {
      Vec3 direction;
      Rgb power;  // L dw
    };
    std::vector<Spot> spots;
    EnvMap smooth;
    std::vector<EnvMap> levels;
    Rgb unoccluded{0, 0, 0};
  };
  // `closed_form_tables`: whether to make what env_closed_form needs. Throws as the
  // constructor for a zero or non-finite normal.
  static std::shared_ptr<const Sky> make_sky(EnvMap residual, const Vec3& plane_normal, bool closed_form_tables);
  // With a sky made for this plane's normal (else Error(kInvalidArgument)), and with its
  // tables if env_closed_form is given.
  ShadowCatcher(const CatcherPlane& plane, const DiskLight& sun, std::shared_ptr<const Sky> sky,
                OcclusionFn occluded, const CatcherSettings& settings = {},
                SunBlockedMomentFn sun_closed_form = {}, EnvBlockedCapsFn env_closed_form = {});

  // p is projected onto the plane first. `seed` picks the sample points (ratio_map uses
  // point_seed(settings.seed, index)).
  //
  // With `env`, the sky's terms are taken from it instead (environment_closed_form's result
  // at a nearby point: the tracer's sub-pixel samples share one per pixel).
  CatcherSample evaluate(const Vec3& p, std::uint32_t seed, const EnvIrradiance* env = nullptr) const;
  // The sky's terms at p by env_closed_form, if it applies there (else false, *env untouched).
  bool environment_closed_form(const Vec3& p, EnvIrradiance* env) const;
  Rgb ratio(const Vec3& p, std::uint32_t seed) const { return evaluate(p, seed).ratio; }

  const CatcherPlane& plane() const { return plane_; }  // normal normalised
  const CatcherSettings& settings() const { return settings_; }

 private:
  CatcherPlane plane_;
  DiskLight sun_;
  std::shared_ptr<const Sky> sky_;
  OcclusionFn occluded_;
  CatcherSettings settings_;
  SunBlockedMomentFn sun_closed_form_;
  EnvBlockedCapsFn env_closed_form_;
  // The residual's irradiance over caps[index] less the earlier caps (cos_half[j] =
  // cos caps[j].half_angle, made once per point).
  Rgb cap_irradiance(const Vec3& n, const std::vector<BlockedCap>& caps,
                     const std::vector<double>& cos_half, std::size_t index) const;
};

// How the catcher is used: the background seen through the plane, times the ratio.
inline Rgb composite_over_background(const Rgb& background, const Rgb& ratio) {
  return Rgb(background.x * ratio.x, background.y * ratio.y, background.z * ratio.z);
}

// The seed of point `index` of a batch: a hash of both, so every point has its own sample
// set whatever thread computes it, and results do not depend on scheduling.
std::uint32_t point_seed(std::uint32_t base, std::uint64_t index);

// ---------------------------------------------------------------------------------------
// Ratio over many points (parallel with oneTBB, deterministic, cancellable)

// ratio[i] = catcher.ratio(points[i], point_seed(settings.seed, i)). `progress` gets the
// fraction done; returning false stops the work and throws Error(kCancelled).
std::vector<Rgb> ratio_map(const ShadowCatcher& catcher, const std::vector<Vec3>& points,
                           const ProgressFn& progress = {});

// A width x height grid of plane points (a texture on the plane): texel (x, y), row-major,
// at corner + (x + 0.5) / width * edge_u + (y + 0.5) / height * edge_v, projected onto
// the plane. Throws Error(kInvalidArgument) for non-positive sizes or non-finite vectors.
struct PlaneGrid {
  Vec3 corner{0, 0, 0};
  Vec3 edge_u{1, 0, 0};
  Vec3 edge_v{0, 1, 0};
  int width = 0;
  int height = 0;
};
std::vector<Vec3> grid_points(const PlaneGrid& grid);
std::vector<Rgb> ratio_map(const ShadowCatcher& catcher, const PlaneGrid& grid,
                           const ProgressFn& progress = {});

// ---------------------------------------------------------------------------------------
// A pinhole camera, for ratio images and the floor overlay

struct CatcherCamera {
  Vec3 position{0, 0, 0};
  Vec3 forward{1, 0, 0};      // viewing direction; normalised on use
  Vec3 up{0, 0, 1};           // any vector not parallel to forward
  double vertical_fov = 0.8;  // full angle, radians, in (0, pi)
  int width = 0;
  int height = 0;
};

// The (unnormalised) ray direction through image point (x, y) in pixels, (0, 0) the top-left
// corner of the image, y down, square pixels:
//   r = f + ((2x/W - 1) (W/H) tan(fov/2)) right + ((1 - 2y/H) tan(fov/2)) up',
// with right = normalize(f x up), up' = right x f. Throws Error(kInvalidArgument) for a bad
// camera.
Vec3 camera_ray(const CatcherCamera& camera, double x, double y);

// The ratio for every pixel: where the ray through the pixel centre meets the plane in front
// of the camera, the catcher's ratio there (seed point_seed(settings.seed, pixel index));
// elsewhere 1 (the background stays as it is). Row-major, row 0 at the top.
std::vector<Rgb> ratio_map(const ShadowCatcher& catcher, const CatcherCamera& camera,
                           const ProgressFn& progress = {});

// ---------------------------------------------------------------------------------------
// Floor debug overlay: lets a user align the floor with the map

enum FloorOverlayBits : std::uint8_t {
  kOverlayFloor = 1,    // the pixel centre's ray meets the plane in front of the camera
  kOverlayGrid = 2,     // it lies on a grid line of the plane
  kOverlayHorizon = 4,  // it lies on the plane's horizon line
};

struct FloorOverlaySettings {
  double grid_spacing = 1;  // world units between lines, > 0
  // Pixels a line passes through are always marked; wider lines also mark pixels whose centre
  // lies within line_width / 2 pixels of the line. > 0.
  double line_width = 1;
  // Lines are drawn only where neighbouring lines are at least this many pixels apart, so
  // the far floor near the horizon does not fill up solid.
  double min_line_gap = 4;
};

// For each pixel (row-major, row 0 at the top) a combination of FloorOverlayBits.
// Grid lines: the plane's frame is make_frame(normal) at plane.point; the lines are
// u = k spacing and v = k spacing (k integer). The horizon is the vanishing line of the
// plane, h(x, y) = r(x, y).n = 0 (r = camera_ray, affine in the pixel position).
// A line passes through a pixel when its function (the grid coordinate g, or h) takes the
// line's value k in [min, max) of the values at the pixel's four corners: level sets of g
// and h are straight image lines (a plane projects projectively), so their extremes over a
// pixel lie at corners, and neighbours share corner values, so a line exactly on a pixel
// edge marks one pixel of the two, never none or both. For line_width > 1 pixels with
// |g - k| / |grad g| < line_width / 2 at the centre are added (grad g from corner
// differences). Grid lines need all four corner rays to meet the plane in front of the
// camera. A camera looking along the normal has no horizon in view. Throws
// Error(kInvalidArgument) for a bad camera, plane or settings.
std::vector<std::uint8_t> floor_overlay(const CatcherCamera& camera, const CatcherPlane& plane,
                                        const FloorOverlaySettings& settings = {});

}  // namespace ibl
