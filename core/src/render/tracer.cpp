#include "ibl/tracer.h"

#include <algorithm>
#include <atomic>
#include <functional>
#include <chrono>
#include <cmath>
#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ibl/dfg.h"
#include "ibl/ggx.h"
#include "prefilter/ggx_kernel.h"
#include "render/display.h"
#include "render/footprint.h"
#include "render/principled.h"
#include "render/sphere_occluders.h"
#include "ibl/error.h"
#include "ibl/limits.h"
#include "sphere/frame.h"
#include "sphere/sampling.h"
#include "sphere/sequence.h"
#include "ibl/shadow_catcher.h"
#include "ibl/sun.h"

namespace ibl {

const EnvMap* Lighting::phong_map(double n) const {
  for (const auto& [exponent, map] : phong) {
    if (exponent == n) return &map;
  }
  return nullptr;
}

const EnvMap* Lighting::ggx_map(double roughness) const {
  for (const auto& [r, map] : ggx) {
    if (r == roughness) return &map;
  }
  return nullptr;
}

void Lighting::add_maps(std::vector<PrefilteredMap> maps) {
  for (PrefilteredMap& pm : maps) {
    reports.push_back(pm.report);
    report_names.push_back(pm.lobe.name());
    if (pm.lobe.kind == Lobe::Kind::kDiffuse) {
      diffuse = std::move(pm.map);
    } else if (pm.lobe.kind == Lobe::Kind::kGgx) {
      ggx.emplace_back(pm.lobe.roughness, std::move(pm.map));
    } else {
      phong.emplace_back(pm.lobe.exponent, std::move(pm.map));
    }
  }
}

std::vector<Lobe> scene_lobes(const Scene& scene) {
  std::vector<Lobe> lobes;
  if (scene_needs_diffuse(scene)) lobes.push_back(Lobe::diffuse());
  for (double n : scene_exponents(scene)) lobes.push_back(Lobe::phong(n));
  for (double r : scene_roughnesses(scene)) lobes.push_back(Lobe::ggx(r));
  return lobes;
}

PrefilterSettings lighting_prefilter_settings(const LightingOptions& options) {
  PrefilterSettings ps;
  ps.method = options.method;
  ps.tolerance = options.tolerance;
  ps.verify = options.verify;
  // Spots 64x the mean, not 16x: with the sun split off, the mean falls and a 16x threshold
  // marks ~2000 sky texels of sunrise.exr as spots (2 s for its four maps); at 64x the eight
  // blender-data residuals need 0-908 spots, 0.04-1.9 s, with every measured error <= 0.19%
  // of the peak (tolerance 0.5%).
  ps.spot_ratio = options.spot_ratio;
  return ps;
}

Lighting split_lighting(EnvMap input, const Scene& scene, const ProgressFn& progress) {
  if (input.empty()) throw Error(ErrorCode::kInvalidArgument, "prepare_lighting: empty map");
  Lighting out;
  if (scene.environment.split_sun) {
    SunAnalysis a = analyze_sun(input, SunSettings{}, progress);
    out.sun_reason = a.reason;
    if (a.has_sun) {
      out.has_sun = true;
      out.sun = a.sun;
      out.residual = std::move(a.residual);
    }
  }
  if (!out.has_sun) out.residual = input;
  out.background = std::move(input);
  return out;
}

Lighting prepare_lighting(EnvMap input, const Scene& scene, const LightingOptions& options,
                          const ProgressFn& progress) {
  const auto start = std::chrono::steady_clock::now();
  // Progress: the sun analysis is quick next to the prefilter; give it a tenth.
  auto part = [&](double lo, double hi) -> ProgressFn {
    if (!progress) return {};
    return [&progress, lo, hi](double f) { return progress(lo + (hi - lo) * f); };
  };
  Lighting out = split_lighting(std::move(input), scene, part(0.0, 0.1));
  const std::vector<Lobe> lobes = scene_lobes(scene);
  if (!lobes.empty()) {
    out.add_maps(prefilter(out.residual, lobes, lighting_prefilter_settings(options), part(0.1, 1.0)));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

namespace {

Vec3 reflect(const Vec3& incoming, const Vec3& n) { return incoming - n * (2.0 * incoming.dot(n)); }

Rgb scale(const Rgb& c, double k) { return c * static_cast<float>(k); }
Rgb mul(const Rgb& a, const Rgb& b) { return Rgb(a.x * b.x, a.y * b.y, a.z * b.z); }

// Everything one render needs, shared read-only by the worker threads.
class Shader {
 public:
  Shader(const Scene& scene, const Lighting& lighting, const FootprintLookup* footprint)
      : scene_(scene), lighting_(lighting), settings_(scene.render), footprint_(footprint) {
    cos_rot_ = std::cos(scene.environment.rotation);
    sin_rot_ = std::sin(scene.environment.rotation);
    intensity_ = static_cast<float>(scene.environment.intensity);
    if (lighting.has_sun) {
      sun_ = lighting.sun;
      sun_.direction = from_map(lighting.sun.direction).normalized();
      sun_energy_ = scale(lighting.sun.irradiance, scene.environment.intensity);
    }
    for (const Material& m : scene.materials) {
      const EnvMap* map = nullptr;
      if (m.has_specular() && !m.is_mirror()) {
        map = m.is_principled() ? lighting.ggx_map(m.roughness) : lighting.phong_map(m.exponent);
      }
      glossy_.push_back(map);
      kernels_.emplace_back(m.is_principled() && !m.is_mirror() ? ggx_alpha(m.roughness) : 1.0);
    }
    for (const SceneObject& o : scene.objects) {
      const Material& m = scene.materials[o.material];
      if (m.has_diffuse() && lighting.diffuse.empty()) {
        throw Error(ErrorCode::kInvalidArgument,
                    "render: object '" + o.name + "' needs the diffuse map, which is missing");
      }
      if (m.has_specular() && !m.is_mirror() && !glossy_[o.material]) {
        throw Error(ErrorCode::kInvalidArgument,
                    "render: object '" + o.name + "' needs the " +
                        (m.is_principled() ? "GGX map of roughness " + std::to_string(m.roughness)
                                           : "Phong map of exponent " + std::to_string(m.exponent)) +
                        ", which is missing");
      }
      if (m.is_principled() && !dfg_) dfg_ = &shared_dfg_table();
    }
  }

  // The map frame is the world rotated by -rotation about +Z.
  Vec3 to_map(const Vec3& w) const {
    return Vec3(cos_rot_ * w.x + sin_rot_ * w.y, -sin_rot_ * w.x + cos_rot_ * w.y, w.z);
  }
  Vec3 from_map(const Vec3& m) const {
    return Vec3(cos_rot_ * m.x - sin_rot_ * m.y, sin_rot_ * m.x + cos_rot_ * m.y, m.z);
  }
  Rgb background(const Vec3& w) const { return lighting_.background.lookup(to_map(w)) * intensity_; }
  // The background's mean over the reflected footprint f about r, `along` its long side.
  Rgb background(const Vec3& r, const Vec3& along, const ReflectedFootprint& f, double* spot_share) const {
    return footprint_ ? footprint_->mean(to_map(r), to_map(along), f, spot_share) * intensity_ : background(r);
  }
  Rgb residual(const Vec3& w) const { return lighting_.residual.lookup(to_map(w)) * intensity_; }
  Rgb diffuse(const Vec3& n) const { return lighting_.diffuse.lookup(to_map(n)) * intensity_; }

  // The radiance toward -incoming of the surface hit at p. depth 0 is a camera ray's hit;
  // a secondary hit (depth >= 1) takes one sun ray, and bounces on (one ray a lobe) while
  // depth < secondary_depth. `spread` is the
  // camera ray's cone (render/footprint.h; 0: none): its reflection's half-angle widens the
  // mirror's lookup and the sun's highlight.
  //
  // *refine (if given) is set where a mirror's footprint is mostly the sun's or a spot's
  // texels: the render then splits the sample into four of half the spread (render()).
  Rgb shade(const Vec3& p, const SurfaceHit& hit, const Vec3& incoming, int material, int depth,
            std::uint32_t seed, double spread = 0, bool* refine = nullptr) const {
    const Material& m = scene_.materials[material];
    const ReflectedFootprint fp = spread > 0 ? reflected_footprint(spread, spread * hit.t, hit.curvature,
                                                                    -incoming.dot(hit.normal))
                                             : ReflectedFootprint{};
    if (m.is_principled()) return shade_principled(p, hit, incoming, material, depth, seed, fp, refine);
    const Vec3& n = hit.normal;
    const Vec3 r = reflect(incoming, n).normalized();
    const Vec3 origin = p + n * hit.offset;
    const bool bounce = bounces(depth);
    const int k = bounce_samples(depth);
    Rgb d(0, 0, 0), s(0, 0, 0);

    if (m.mix < 1) d = mul(m.albedo, diffuse_light(n, origin, depth, seed));

    if (m.mix > 0) {
      Rgb sm;
      if (m.is_mirror()) {
        sm = mirror_light(origin, n, r, bounce, depth, seed, fp, refine);
      } else {
        sm = glossy_[material]->lookup(to_map(r)) * intensity_;
        if (bounce) {
          Rgb correction(0, 0, 0);
          for (int i = 0; i < k; ++i) {
            const Vec3 w = sample_phong_lobe(r, m.exponent, sobol_2d(static_cast<std::uint32_t>(i), seed ^ 0xc2b2ae35u));
            if (n.dot(w) <= 0) {
              correction += residual(w);  // below the surface: the surface itself blocks it
            } else if (auto l = secondary(origin, w, seed + 7919u * static_cast<std::uint32_t>(i + 1), depth)) {
              correction += residual(w) - *l;
            }
          }
          sm = non_negative(sm - scale(correction, 1.0 / k));
        }
      }
      s = mul(m.specular, sm);
    }

    if (lighting_.has_sun) {
      // Sun: E_sun <f V> over cone samples (pdf 1 / (2pi extent) cancels against L_sun).
      const int ns = depth == 0 ? settings_.sun_samples : 1;
      double dsum = 0, ssum = 0;
      const bool glossy = m.mix > 0 && !m.is_mirror();
      // The footprint (per-axis variance V) widens the lobe (per-axis variance 1 / n) as the
      // convolution of the two: 1 / n' = 1 / n + V (the lobe's own prefiltering, as
      // Kaplanyan et al. 2016 add a pixel's normal variance to the roughness).
      const double exponent = glossy ? 1.0 / (1.0 / m.exponent + fp.variance()) : m.exponent;
      const double norm = (exponent + 1.0) / kTwoPi;
      for (int i = 0; i < ns; ++i) {
        const Vec3 w = sun_sample(i, seed);
        const double cn = n.dot(w);
        if (cn <= 0) continue;  // below the surface: the surface itself blocks it
        const double cr = glossy ? r.dot(w) : 0.0;
        const double lobe = (glossy && cr > 0) ? norm * std::pow(cr, exponent) : 0.0;
        if (m.mix == 1 && lobe == 0) continue;
        if (scene_.occluded(Ray{origin, w}, 0, kInf)) continue;
        dsum += cn;
        ssum += lobe;
      }
      if (m.mix < 1) d += mul(m.albedo, scale(sun_energy_, dsum / (ns * kPi)));
      if (glossy) s += mul(m.specular, scale(sun_energy_, ssum / ns));
    }

    return scale(d, 1.0 - m.mix) + scale(clamp_specular(s), m.mix);
  }

  // A Principled material (render/principled.h): the diffuse map at n times W_d, the GGX map
  // of its roughness at Frostbite's direction times S(mu, F0) (the split sum), and the sun's
  // cone samples through the full BRDF. With secondary rays the GGX map gets the control
  // variate of the Phong lobe for the directions other objects block, drawn from the map's
  // own kernel around the fetch direction (sample_ggx_reflection with n = v = d, pdf D / 4)
  // and weighted by kernel / pdf, so that unblocked directions cancel in expectation.
  Rgb shade_principled(const Vec3& p, const SurfaceHit& hit, const Vec3& incoming, int material,
                       int depth, std::uint32_t seed, const ReflectedFootprint& fp, bool* refine) const {
    const Material& m = scene_.materials[material];
    const Vec3& n = hit.normal;
    const Vec3 v = incoming * -1.0;
    const Vec3 r = reflect(incoming, n).normalized();
    const Vec3 origin = p + n * hit.offset;
    const bool bounce = bounces(depth);
    const int k = bounce_samples(depth);
    const PrincipledPoint pp = principled_point(m, n.dot(v), *dfg_);
    Rgb d(0, 0, 0), sm;

    if (m.has_diffuse()) d = mul(pp.diffuse_weight, diffuse_light(n, origin, depth, seed));
    if (pp.mirror) {
      sm = mirror_light(origin, n, r, bounce, depth, seed, fp, refine);
    } else {
      const Vec3 f = frostbite_direction(n, r, pp.alpha);
      sm = glossy_[material]->lookup(to_map(f)) * intensity_;
      if (bounce) {
        const GgxKernel& kernel = kernels_[material];
        Rgb correction(0, 0, 0);
        for (int i = 0; i < k; ++i) {
          const Vec3 w = sample_ggx_reflection(pp.alpha, f, f, sobol_2d(static_cast<std::uint32_t>(i), seed ^ 0xc2b2ae35u));
          const double pdf = pdf_ggx_reflection(pp.alpha, f, f, w);
          const double weight = pdf > 0 ? kernel.at(f.dot(w)) / pdf : 0.0;
          // Directions below the surface are left alone: unlike Phong's map times a colour,
          // the split sum's second factor S already takes out what the horizon cuts off
          // (G2 and n.l in A and B), so removing them from the map as well would count the
          // cut twice (measured: studio's metal of roughness 1 went from 8.3% to 13.4% off
          // Cycles when they were removed).
          if (!(weight > 0) || n.dot(w) <= 0) continue;
          if (auto l = secondary(origin, w, seed + 7919u * static_cast<std::uint32_t>(i + 1), depth)) {
            correction += scale(residual(w) - *l, weight);
          }
        }
        sm = non_negative(sm - scale(correction, 1.0 / k));
      }
    }
    Rgb s = mul(pp.specular_albedo, sm);

    if (lighting_.has_sun) {
      const int ns = depth == 0 ? settings_.sun_samples : 1;
      double dsum = 0;
      Rgb ssum(0, 0, 0);
      // The footprint widens the sun's GGX highlight: its per-axis variance V in the reflected
      // direction is V / 4 in the half vector's slope, which Beckmann-like lobes hold as
      // alpha^2 / 2 (Kaplanyan et al. 2016): alpha'^2 = alpha^2 + V / 2. W_d and S stay the
      // material's.
      PrincipledPoint sun_pp = pp;
      if (!pp.mirror) sun_pp.alpha = std::sqrt(pp.alpha * pp.alpha + 0.5 * fp.variance());
      for (int i = 0; i < ns; ++i) {
        const Vec3 w = sun_sample(i, seed);
        const double cn = n.dot(w);
        if (cn <= 0) continue;
        const Rgb f = principled_eval(sun_pp, n, v, w);
        if (f.x <= 0 && f.y <= 0 && f.z <= 0) continue;
        if (scene_.occluded(Ray{origin, w}, 0, kInf)) continue;
        dsum += cn;
        ssum += f - scale(pp.diffuse_weight, cn / kPi);
      }
      d += mul(pp.diffuse_weight, scale(sun_energy_, dsum / (ns * kPi)));
      s += mul(sun_energy_, scale(ssum, 1.0 / ns));
    }
    return d + clamp_specular(s);
  }

  // The diffuse map's light at n (E / pi), with the bounce's control variate or the bent
  // normal when the settings ask (tracer.h).
  Rgb diffuse_light(const Vec3& n, const Vec3& origin, int depth, std::uint32_t seed) const {
    if (bounces(depth)) {
      const int k = bounce_samples(depth);
      Rgb dm = diffuse(n);
      Rgb correction(0, 0, 0);
      for (int i = 0; i < k; ++i) {
        const Vec3 w = sample_cosine_hemisphere(n, sobol_2d(static_cast<std::uint32_t>(i), seed ^ 0x9e3779b9u));
        if (auto l = secondary(origin, w, seed + static_cast<std::uint32_t>(i), depth)) {
          correction += residual(w) - *l;
        }
      }
      return non_negative(dm - scale(correction, 1.0 / k));
    }
    if (depth == 0 && settings_.bent_normals) {
      const int k = settings_.secondary_samples;
      Vec3 sum(0, 0, 0);
      int open = 0;
      for (int i = 0; i < k; ++i) {
        const Vec3 w = sample_cosine_hemisphere(n, sobol_2d(static_cast<std::uint32_t>(i), seed ^ 0x9e3779b9u));
        if (!scene_.occluded(Ray{origin, w}, 0, kInf)) {
          sum += w;
          ++open;
        }
      }
      return open > 0 && sum.length() > 0 ? scale(diffuse(sum.normalized()), double(open) / k) : Rgb(0, 0, 0);
    }
    return diffuse(n);
  }

  // A mirror's light along r (normal n): the traced ray's hit with secondary rays, else the
  // input map (its mean over the reflected footprint fp, whose long side lies in the plane of
  // n and r).
  Rgb mirror_light(const Vec3& origin, const Vec3& n, const Vec3& r, bool bounce, int depth,
                   std::uint32_t seed, const ReflectedFootprint& fp, bool* refine) const {
    std::optional<Rgb> l;
    if (bounce) l = secondary(origin, r, seed ^ 0x85ebca6bu, depth);
    if (l) return *l;
    if (!(fp.across > 0)) return background(r);
    Vec3 along = n - r * n.dot(r);
    const double len = along.length();
    along = len > 1e-12 ? along * (1.0 / len) : make_frame(r).t;
    double share = 0;
    const Rgb seen = background(r, along, fp, refine ? &share : nullptr);
    if (refine && share > kRefineShare) *refine = true;
    return seen;
  }

  static constexpr double kRefineShare = 0.25;

  // A control variate's estimate (the map's light less the blocked directions' map light,
  // plus what the traced rays brought back) is unbiased but can fall below 0 when a few rays
  // take out a bright direction the map spreads (one ray a lobe past the first bounce did:
  // a black pixel on the mirror). Light is not negative: the estimate is clamped at 0, a bias
  // only where it would have been negative.
  static Rgb non_negative(const Rgb& c) {
    return Rgb(std::max(c.x, 0.0f), std::max(c.y, 0.0f), std::max(c.z, 0.0f));
  }

  // The i-th direction uniform in the sun's cone (pdf 1 / (2pi extent)).
  Vec3 sun_sample(int i, std::uint32_t seed) const {
    return sample_uniform_cone(sun_.direction, sun_.extent, sobol_2d(static_cast<std::uint32_t>(i), seed ^ 0x27d4eb2fu));
  }

  Rgb clamp_specular(const Rgb& s) const {
    if (!std::isfinite(settings_.specular_clamp)) return s;
    const double y = luminance(s);
    return y > settings_.specular_clamp ? scale(s, settings_.specular_clamp / y) : s;
  }

  // The radiance a secondary ray from `origin` (a hit at `depth`) along w brings back if it
  // hits an object (shaded at depth + 1), or nothing if it escapes.
  std::optional<Rgb> secondary(const Vec3& origin, const Vec3& w, std::uint32_t seed, int depth) const {
    SurfaceHit h;
    int obj = -1;
    if (!scene_.intersect(Ray{origin, w}, 0, kInf, &h, &obj)) return std::nullopt;
    return shade(origin + w * h.t, h, w, scene_.objects[obj].material, depth + 1, seed);
  }

  // Whether a hit at `depth` traces its lobes' blocked directions (secondary_rays), and with
  // how many rays: the settings' count at the camera's hit, one further on (a path: the
  // pixel's many samples average it), so the cost grows with depth, not as its power.
  bool bounces(int depth) const { return settings_.secondary_rays && depth < settings_.secondary_depth; }
  int bounce_samples(int depth) const { return depth == 0 ? settings_.secondary_samples : 1; }

  static constexpr double kInf = std::numeric_limits<double>::infinity();

 private:
  const Scene& scene_;
  const Lighting& lighting_;
  const RenderSettings& settings_;
  double cos_rot_ = 1, sin_rot_ = 0;
  float intensity_ = 1;
  DiskLight sun_;
  Rgb sun_energy_{0, 0, 0};
  std::vector<const EnvMap*> glossy_;  // per material: its Phong or GGX map
  std::vector<GgxKernel> kernels_;     // per material: the GGX map's kernel (alpha 1 if none)
  const DfgTable* dfg_ = nullptr;      // when some object is Principled
  const FootprintLookup* footprint_;   // with settings.footprints, else null
};

// The floor's ratio, in the world frame: the catcher works in the map frame (its residual
// sampler and sun are there), so points and rays are rotated on the way in and out.
class Floor {
 public:
  Floor(const Scene& scene, const Lighting& lighting, const Shader& shader, int spp,
        const std::shared_ptr<const ShadowCatcher::Sky>& sky)
      : scene_(scene), shader_(shader) {
    const FloorSpec& f = scene.floor;
    enabled_ = f.enabled && (f.shadows || f.occlusion);
    if (!enabled_) return;
    CatcherSettings cs;
    cs.sun_samples = std::max(1, (f.sun_samples + spp - 1) / spp);
    cs.env_samples = std::max(1, (f.env_samples + spp - 1) / spp);
    cs.occlusion_distance = f.occlusion_distance;
    cs.seed = scene.render.seed;
    DiskLight sun = lighting.has_sun ? lighting.sun : DiskLight{};
    const Shader* sh = &shader;
    const Scene* sc = &scene;
    OcclusionFn occluded = [sh, sc](const Vec3& o, const Vec3& d, double t_max) {
      return sc->occluded(Ray{sh->from_map(o), sh->from_map(d)}, 0, t_max);
    };
    catcher_.emplace(horizontal_plane(f.height), sun, sky, occluded, cs,
                     sun_blocked_by_spheres(scene, sun, scene.environment.rotation),
                     sky_blocked_by_spheres(scene, f.occlusion_distance, f.height, scene.environment.rotation));
    has_sun_ = lighting.has_sun;
    sun_dir_ = shader.from_map(sun.direction).normalized();
    sun_half_angle_ = sun.half_angle;
    for (const SceneObject& o : scene.objects) {
      const Bounds b = o.shape->bounds();
      const Vec3 c = b.center();
      bounds_.push_back({c, (b.hi - b.lo).length() * 0.5});
    }
  }

  // Whether some object could block a ray from p that the catcher traces: its bounding
  // sphere meets the sun's cone, or lies within the occlusion distance. Where nothing can,
  // the catcher's ratio is exactly 1 (its sums are equal when no ray is blocked), so the
  // shortcut changes no pixel and skips most of the floor.
  bool may_be_occluded(const Vec3& p) const {
    const FloorSpec& f = scene_.floor;
    for (const BoundingSphere& b : bounds_) {
      if (!std::isfinite(b.radius)) return true;
      const Vec3 d = b.center - p;
      const double dist = d.length();
      if (dist <= b.radius) return true;
      if (f.occlusion && dist - b.radius < f.occlusion_distance) return true;
      if (f.shadows && has_sun_) {
        const double angle = std::acos(std::max(-1.0, std::min(1.0, d.dot(sun_dir_) / dist)));
        if (angle <= sun_half_angle_ + std::asin(b.radius / dist) + 1e-9) return true;
      }
    }
    return false;
  }

  bool enabled() const { return enabled_; }

  // The sky's terms at the floor point p in closed form, where the catcher has one there.
  bool environment(const Vec3& p, EnvIrradiance* env) const {
    return enabled_ && catcher_->environment_closed_form(shader_.to_map(p), env);
  }

  // `env`, if given, replaces the catcher's sky terms at p (SkyGrid's interpolation).
  Rgb ratio(const Vec3& p, std::uint32_t seed, const EnvIrradiance* sky = nullptr) const {
    if (!enabled_) return Rgb(1, 1, 1);
    if (!may_be_occluded(p)) return Rgb(1, 1, 1);
    const CatcherSample c = catcher_->evaluate(shader_.to_map(p), seed, sky);
    const FloorSpec& f = scene_.floor;
    const double v = f.shadows ? c.sun_visibility : 1.0;
    const Rgb env = f.occlusion ? c.env_occluded : c.env_unoccluded;
    Rgb out;
    for (int i = 0; i < 3; ++i) {
      const double den = double(c.sun_unoccluded[i]) + c.env_unoccluded[i];
      out[i] = den > 0 ? static_cast<float>((c.sun_unoccluded[i] * v + env[i]) / den) : 1.0f;
    }
    return out;
  }

 private:
  const Scene& scene_;
  const Shader& shader_;
  bool enabled_ = false;
  std::optional<ShadowCatcher> catcher_;
  struct BoundingSphere {
    Vec3 center;
    double radius;
  };
  std::vector<BoundingSphere> bounds_;
  bool has_sun_ = false;
  Vec3 sun_dir_{0, 0, 1};
  double sun_half_angle_ = 0;
};

// The floor's sky terms on a grid of every second pixel, interpolated for the samples between:
// in closed form they are smooth over a few pixels (the caps change with the distance to the
// spheres, metres, not pixels), and they were 70% of five_spheres' render. The nodes are the
// floor points of the camera rays through them, seen or hidden: the closed form does not
// care what the camera sees. A sample with a node whose ray misses the floor, or where the
// closed form does not apply, is left to the catcher.
class SkyGrid {
 public:
  static constexpr int kStep = 2;
  static constexpr double kMaxSpread = 0.1;  // across a cell, of the blend (+ 0.2 x this of the open sky)
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  SkyGrid(const Scene& scene, const Floor& floor) {
    const Camera& cam = scene.camera;
    if (!floor.enabled() || !scene.floor.occlusion || !(cam.position.z > scene.floor.height)) return;
    cc_ = catcher_camera(cam);
    nx_ = cam.width / kStep + 2;
    ny_ = cam.height / kStep + 2;
    nodes_.assign(static_cast<std::size_t>(nx_) * ny_, Node{});
    const double z = scene.floor.height;
    const Vec3 o = cam.position;
    tbb::parallel_for(tbb::blocked_range<int>(0, ny_), [&](const tbb::blocked_range<int>& rows) {
      for (int j = rows.begin(); j != rows.end(); ++j)
        for (int i = 0; i < nx_; ++i) {
          const Vec3 d = camera_ray(cc_, kStep * i + 0.5, kStep * j + 0.5).normalized();
          if (!(d.z < 0)) continue;
          Vec3 p = o + d * ((z - o.z) / d.z);
          p.z = z;
          Node& n = nodes_[static_cast<std::size_t>(j) * nx_ + i];
          n.valid = floor.environment(p, &n.env);
        }
    });
    active_ = true;
  }

  // The sky terms at image position (x, y), if all four nodes around it have them.
  bool at(double x, double y, EnvIrradiance* env) const {
    if (!active_) return false;
    const double u = (x - 0.5) / kStep, v = (y - 0.5) / kStep;
    const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
    if (i < 0 || j < 0 || i + 1 >= nx_ || j + 1 >= ny_) return false;
    const double fu = u - i, fv = v - j;
    const Node* n[4] = {&node(i, j), &node(i + 1, j), &node(i, j + 1), &node(i + 1, j + 1)};
    const double w[4] = {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv};
    Rgb un(0, 0, 0), oc(0, 0, 0);
    double lo = kInf, hi = -kInf;
    for (int k = 0; k < 4; ++k) {
      if (!n[k]->valid) return false;
      un += n[k]->env.unoccluded * static_cast<float>(w[k]);
      oc += n[k]->env.occluded * static_cast<float>(w[k]);
      lo = std::min(lo, double(luminance(n[k]->env.occluded)));
      hi = std::max(hi, double(luminance(n[k]->env.occluded)));
    }
    // Where the occlusion changes fast across the cell (the spheres' contact points, where
    // it goes to 1 within a pixel), the point is left to the catcher: a bilinear blend of
    // nodes 0.02 and 0.3 of the sky would put 50% errors into dark pixels.
    if (hi - lo > kMaxSpread * luminance(oc) + 0.2 * kMaxSpread * luminance(un)) return false;
    env->unoccluded = un;
    env->occluded = oc;
    return true;
  }

 private:
  struct Node {
    bool valid = false;
    EnvIrradiance env;
  };
  const Node& node(int i, int j) const { return nodes_[static_cast<std::size_t>(j) * nx_ + i]; }
  CatcherCamera cc_;
  int nx_ = 0, ny_ = 0;
  bool active_ = false;
  std::vector<Node> nodes_;
};

}  // namespace

CatcherCamera catcher_camera(const Camera& cam) {
  CatcherCamera cc;
  cc.position = cam.position;
  cc.forward = cam.look_at - cam.position;
  cc.up = cam.up;
  cc.vertical_fov = cam.vertical_fov;
  cc.width = cam.width;
  cc.height = cam.height;
  return cc;
}

namespace {

// What the frames of one scene and lighting share, made once (render_turntable): nothing
// here depends on where the environment is turned, since the maps stay in their own frame.
struct FrameShared {
  std::optional<FootprintLookup> footprint;
  std::shared_ptr<const ShadowCatcher::Sky> sky;  // the floor's, if it has one
};

void make_frame_shared(const Scene& scene, const Lighting& lighting, FrameShared* out) {
  if (scene.render.footprints) out->footprint.emplace(lighting.background, lighting.residual);
  const FloorSpec& f = scene.floor;
  if (f.enabled && (f.shadows || f.occlusion)) {
    const bool closed = static_cast<bool>(sky_blocked_by_spheres(scene, f.occlusion_distance, f.height, 0.0));
    out->sky = ShadowCatcher::make_sky(lighting.residual, horizontal_plane(f.height).normal, closed);
  }
}

RenderResult render_frame(const Scene& scene, const Lighting& lighting, const FrameShared& shared,
                          const ProgressFn& progress) {
  // The scene was validated by render() or render_turntable(), whose turned copies differ
  // from it only by a finite rotation.
  const auto start = std::chrono::steady_clock::now();
  const Shader shader(scene, lighting, shared.footprint ? &*shared.footprint : nullptr);
  const RenderSettings& rs = scene.render;
  const int spp = rs.samples;
  const int gx = std::max(1, static_cast<int>(std::lround(std::sqrt(double(spp)))));
  const int gy = (spp + gx - 1) / gx;  // a gx x gy grid of strata, the first spp used
  const Floor floor(scene, lighting, shader, spp, shared.sky);
  const SkyGrid sky(scene, floor);

  const Camera& cam = scene.camera;
  const CatcherCamera cc = catcher_camera(cam);
  // The ray cones' spread (render/footprint.h): a pixel's angle at the image centre,
  // 2 tan(fov / 2) / height, or a stratum's (over sqrt(gx gy)) when the samples are spread
  // over the pixel; off the centre the pixel subtends s^2 cos^3 of the angle to the axis, so
  // its width goes as cos^1.5. With footprints the samples sit at their strata's centres:
  // the footprint filters what a jitter inside the stratum would, and a jittered footprint
  // would be the box filter twice (a tent two pixels wide) with the jitter's noise.
  const double pixel_angle = rs.footprints ? 2.0 * std::tan(0.5 * cam.vertical_fov) / cam.height /
                                                 (rs.jitter ? std::sqrt(double(gx * gy)) : 1.0)
                                           : 0.0;
  const Vec3 forward = (cam.look_at - cam.position).normalized();

  RenderResult out;
  out.width = cam.width;
  out.height = cam.height;
  const std::size_t pixels = static_cast<std::size_t>(cam.width) * cam.height;
  out.linear.assign(pixels, Rgb(0, 0, 0));
  out.display.assign(3 * pixels, 0);
  const double floor_z = scene.floor.height;
  const bool floor_on = scene.floor.enabled;

  // One sample at image position (sx, sy) standing for a cell of w x h pixels. Where a
  // mirror's footprint is mostly the sun's or a spot's texels, the cell is split into four,
  // up to kMaxRefine times (16 samples): the footprint is linearised at its centre, and the
  // speck's share of a cell near a silhouette is misjudged by the reflection's curvature
  // across it, which halving the cell quarters.
  constexpr int kMaxRefine = 2;
  std::atomic<long long> refined{0};
  const std::function<Rgb(double, double, double, double, int, std::uint32_t)> sample =
      [&](double sx, double sy, double w, double h, int level, std::uint32_t sseed) -> Rgb {
    const Vec3 dir = camera_ray(cc, sx, sy).normalized();
    const Ray ray{cam.position, dir};
    SurfaceHit hit;
    int obj = -1;
    const double cos_axis = std::max(0.0, dir.dot(forward));
    const double spread = pixel_angle * cos_axis * std::sqrt(cos_axis) * std::pow(0.5, level);
    if (scene.intersect(ray, 0, Shader::kInf, &hit, &obj)) {
      bool refine = false;
      const Rgb c = shader.shade(ray.origin + dir * hit.t, hit, dir, scene.objects[obj].material, 0, sseed, spread,
                                 level < kMaxRefine && spread > 0 ? &refine : nullptr);
      if (!refine) return c;
      refined += 4;
      Rgb sum(0, 0, 0);
      for (int k = 0; k < 4; ++k) {
        sum += sample(sx + (k % 2 - 0.5) * 0.5 * w, sy + (k / 2 - 0.5) * 0.5 * h, 0.5 * w, 0.5 * h, level + 1,
                      point_seed(sseed, static_cast<std::uint64_t>(k) + 1));
      }
      return scale(sum, 0.25);
    }
    // The background itself stays a point lookup per sample, as Cycles and POV-Ray read it:
    // a camera pixel is about a texel, where a mip level would only blur it.
    Rgb c = shader.background(dir);
    if (floor_on && dir.z < 0 && cam.position.z > floor_z) {
      const double t = (floor_z - cam.position.z) / dir.z;
      Vec3 p = cam.position + dir * t;
      p.z = floor_z;
      EnvIrradiance env;
      const bool grid = sky.at(sx, sy, &env);
      c = composite_over_background(c, floor.ratio(p, sseed, grid ? &env : nullptr));
    }
    return c;
  };

  ProgressTracker tracker(progress, cam.height);
  tbb::parallel_for(tbb::blocked_range<int>(0, cam.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      if (tracker.cancelled()) return;
      for (int x = 0; x < cam.width; ++x) {
        const std::size_t index = static_cast<std::size_t>(y) * cam.width + x;
        const std::uint32_t pseed = point_seed(rs.seed, index);
        Pcg32 rng(pseed);
        Rgb sum(0, 0, 0), display_sum(0, 0, 0);
        for (int i = 0; i < spp; ++i) {
          const Vec2 jitter = !rs.jitter      ? Vec2(0.5, 0.5)
                              : rs.footprints ? Vec2((i % gx + 0.5) / gx, (i / gx + 0.5) / gy)
                                              : stratified_2d(i, gx, gy, rng);
          const std::uint32_t sseed = point_seed(pseed, static_cast<std::uint64_t>(i) + 1);
          const Rgb c = sample(x + jitter.x, y + jitter.y, rs.jitter ? 1.0 / gx : 1.0, rs.jitter ? 1.0 / gy : 1.0, 0, sseed);
          sum += c;
          if (rs.tonemap_before_average) display_sum += tonemap(rs.tonemap, c, rs.exposure);
        }
        const Rgb mean = scale(sum, 1.0 / spp);
        out.linear[index] = mean;
        const Rgb shown = rs.tonemap_before_average ? scale(display_sum, 1.0 / spp)
                                                    : tonemap(rs.tonemap, mean, rs.exposure);
        for (int ch = 0; ch < 3; ++ch) out.display[3 * index + ch] = srgb_encode(shown[ch]);
      }
      tracker.advance(1);
    }
  });
  tracker.throw_if_cancelled();
  tracker.finish();
  out.primary_rays = static_cast<long long>(pixels) * spp + refined.load();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}


}  // namespace

RenderResult render(const Scene& scene, const Lighting& lighting, const ProgressFn& progress) {
  scene.validate();
  if (lighting.background.empty()) {
    throw Error(ErrorCode::kInvalidArgument, "render: the lighting has no background map");
  }
  FrameShared shared;
  make_frame_shared(scene, lighting, &shared);
  return render_frame(scene, lighting, shared, progress);
}

double render_turntable(const Scene& scene, const Lighting& lighting, int frames, const FrameFn& on_frame,
                        const ProgressFn& progress) {
  if (frames < 1 || frames > kMaxTurntableFrames) {
    throw Error(ErrorCode::kInvalidArgument, "render_turntable: frames must be in [1, " +
                                                 std::to_string(kMaxTurntableFrames) + "]");
  }
  scene.validate();
  if (lighting.background.empty()) {
    throw Error(ErrorCode::kInvalidArgument, "render: the lighting has no background map");
  }
  FrameShared shared;
  make_frame_shared(scene, lighting, &shared);
  Scene turned = scene;
  double seconds = 0;
  for (int k = 0; k < frames; ++k) {
    turned.environment.rotation = scene.environment.rotation + kTwoPi * k / frames;
    const ProgressFn part = [&progress, k, frames](double f) { return !progress || progress((k + f) / frames); };
    const RenderResult r = render_frame(turned, lighting, shared, part);
    seconds += r.seconds;
    if (on_frame) on_frame(k, r);
  }
  return seconds;
}

}  // namespace ibl
