#include "ibl/reference_tracer.h"

#include <chrono>
#include <cmath>
#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ibl/dfg.h"
#include "ibl/env_sampler.h"
#include "ibl/ggx.h"
#include "ibl/error.h"
#include "render/principled.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"
#include "sphere/sequence.h"
#include "ibl/shadow_catcher.h"
#include "ibl/tracer.h"

namespace ibl {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class PathTracer {
 public:
  PathTracer(const Scene& scene, const EnvMap& map)
      : scene_(scene), map_(map), sampler_(map) {
    cos_ = std::cos(scene.environment.rotation);
    sin_ = std::sin(scene.environment.rotation);
    intensity_ = static_cast<float>(scene.environment.intensity);
    if (scene_has_principled(scene)) dfg_ = &shared_dfg_table();
  }
  Vec3 to_map(const Vec3& w) const { return Vec3(cos_ * w.x + sin_ * w.y, -sin_ * w.x + cos_ * w.y, w.z); }
  Vec3 from_map(const Vec3& m) const { return Vec3(cos_ * m.x - sin_ * m.y, sin_ * m.x + cos_ * m.y, m.z); }
  Rgb background(const Vec3& w) const { return map_.lookup(to_map(w)) * intensity_; }
  Rgb texel(const Vec3& w) const { return map_.lookup_nearest(to_map(w)) * intensity_; }
  double pdf_env(const Vec3& w) const { return sampler_.pdf(to_map(w)); }

  // The BRDF at one path vertex as the path tracer needs it: k(w) (the BRDF times n.w, per
  // channel), the pdf of its sampler over solid angle, and that sampler. Phong: the mixture
  // of the header (cosine with probability 1 - mix, pdf cos / pi; Phong otherwise, pdf
  // (n+1)/2pi cos^n). Principled (render/principled.h): GGX's sampler with probability
  // p_s = Y(S) / (Y(S) + Y(W_d)) (pdf D (n.h) / (4 v.h), ggx.h), cosine otherwise; the pdf is
  // the mixture's, p_s pdf_ggx + (1 - p_s) cos / pi.
  struct Vertex {
    const Material* m = nullptr;
    Vec3 n, v, r;
    bool principled = false;
    PrincipledPoint pp;
    double p_specular = 0;  // the probability of the specular sampler

    Rgb k(const Vec3& w) const {
      if (principled) return principled_eval(pp, n, v, w);
      const double cn = n.dot(w);
      if (cn <= 0) return Rgb(0, 0, 0);
      const double d = (1 - m->mix) * cn / kPi;
      const double cr = r.dot(w);
      const double s = cr > 0 ? m->mix * (m->exponent + 1) / kTwoPi * std::pow(cr, m->exponent) : 0.0;
      return Rgb(static_cast<float>(m->albedo.x * d + m->specular.x * s),
                 static_cast<float>(m->albedo.y * d + m->specular.y * s),
                 static_cast<float>(m->albedo.z * d + m->specular.z * s));
    }
    double pdf(const Vec3& w) const {
      const double diffuse = (1 - p_specular) * pdf_cosine_hemisphere(n.dot(w));
      if (p_specular <= 0) return diffuse;
      return diffuse + p_specular * (principled ? pdf_ggx_reflection(pp.alpha, n, v, w)
                                                : pdf_phong_lobe(r.dot(w), m->exponent));
    }
    Vec3 sample(double choice, const Vec2& u) const {
      if (choice >= p_specular) return sample_cosine_hemisphere(n, u);
      return principled ? sample_ggx_reflection(pp.alpha, n, v, u) : sample_phong_lobe(r, m->exponent, u);
    }
  };

  // One path from a camera-ray hit.
  Rgb path(Ray ray, SurfaceHit hit, int object, const ReferenceSettings& s, Pcg32& rng,
           std::uint32_t seed, std::uint32_t index) const {
    Rgb sum(0, 0, 0);
    Rgb beta(1, 1, 1);
    for (int bounce = 0; bounce < s.max_bounces; ++bounce) {
      const Material& m = scene_.materials[scene_.objects[object].material];
      const Vec3 p = ray.origin + ray.direction * hit.t;
      const Vec3& n = hit.normal;
      const Vec3 r = (ray.direction - n * (2 * ray.direction.dot(n))).normalized();
      const Vec3 origin = p + n * hit.offset;
      Vertex vx;
      vx.m = &m;
      vx.n = n;
      vx.v = ray.direction * -1.0;
      vx.r = r;
      Rgb mirror_weight(0, 0, 0);  // the delta's weight, if the vertex has one
      double p_mirror = 0;         // and the probability of following it
      if (m.is_principled()) {
        vx.principled = true;
        vx.pp = principled_point(m, n.dot(vx.v), *dfg_);
        const double ys = luminance(vx.pp.specular_albedo), yd = luminance(vx.pp.diffuse_weight);
        if (!(ys + yd > 0)) return sum;
        if (vx.pp.mirror) {
          mirror_weight = vx.pp.specular_albedo;
          p_mirror = ys / (ys + yd);
        } else {
          vx.p_specular = ys / (ys + yd);
        }
      } else if (m.is_mirror()) {
        mirror_weight = m.specular;
        p_mirror = 1;
      } else {
        vx.p_specular = m.mix;
      }
      // A delta (the mirror) is followed with probability p_mirror; otherwise the vertex's
      // other lobes are sampled, weighted by 1 / (1 - p_mirror).
      if (p_mirror > 0 && (p_mirror >= 1 || rng.next_double() < p_mirror)) {
        beta = Rgb(beta.x * mirror_weight.x, beta.y * mirror_weight.y, beta.z * mirror_weight.z) *
               static_cast<float>(1.0 / p_mirror);
        ray = Ray{origin, r};
        SurfaceHit next;
        int obj = -1;
        if (!scene_.intersect(ray, 0, kInf, &next, &obj)) {
          const Rgb l = background(r);
          sum += Rgb(beta.x * l.x, beta.y * l.y, beta.z * l.z);
          return sum;
        }
        hit = next;
        object = obj;
        continue;
      }
      if (p_mirror > 0) beta = beta * static_cast<float>(1.0 / (1.0 - p_mirror));
      const std::uint32_t dim = seed + 0x9e3779b9u * static_cast<std::uint32_t>(bounce + 1);
      // The map's sample (next-event estimation), balance heuristic.
      {
        DirectionSample ds = sampler_.sample(sobol_2d(index, dim));
        const Vec3 w = from_map(ds.direction);
        const Rgb k = vx.k(w);
        if ((k.x > 0 || k.y > 0 || k.z > 0) && !scene_.occluded(Ray{origin, w}, 0, kInf)) {
          const double den = ds.pdf + vx.pdf(w);
          const Rgb l = texel(w);
          sum += Rgb(beta.x * k.x * l.x, beta.y * k.y * l.y, beta.z * k.z * l.z) * static_cast<float>(1.0 / den);
        }
      }
      // The material's sample: escapes (MIS-weighted light) or continues the path.
      const Vec2 u = sobol_2d(index, dim ^ 0x5bd1e995u);
      const Vec3 w = vx.sample(rng.next_double(), u);
      const Rgb k = vx.k(w);
      if (k.x <= 0 && k.y <= 0 && k.z <= 0) return sum;
      const double pm = vx.pdf(w);
      if (!(pm > 0)) return sum;
      SurfaceHit next;
      int obj = -1;
      if (!scene_.intersect(Ray{origin, w}, 0, kInf, &next, &obj)) {
        const double den = pm + pdf_env(w);
        const Rgb l = texel(w);
        sum += Rgb(beta.x * k.x * l.x, beta.y * k.y * l.y, beta.z * k.z * l.z) * static_cast<float>(1.0 / den);
        return sum;
      }
      beta = Rgb(beta.x * k.x, beta.y * k.y, beta.z * k.z) * static_cast<float>(1.0 / pm);
      ray = Ray{origin, w};
      hit = next;
      object = obj;
    }
    return sum;
  }

 private:
  const Scene& scene_;
  const EnvMap& map_;
  EnvSampler sampler_;
  const DfgTable* dfg_ = nullptr;  // when some object is Principled
  double cos_ = 1, sin_ = 0;
  float intensity_ = 1;
};

}  // namespace

ReferenceResult render_reference(const Scene& scene, const EnvMap& input,
                                 const ReferenceSettings& s, const ProgressFn& progress) {
  const auto start = std::chrono::steady_clock::now();
  scene.validate();
  if (input.empty()) throw Error(ErrorCode::kInvalidArgument, "render_reference: empty map");
  if (s.samples < 1 || s.max_bounces < 1 || s.floor_samples < 1) {
    throw Error(ErrorCode::kInvalidArgument, "render_reference: samples and bounces must be >= 1");
  }
  const PathTracer pt(scene, input);
  const Camera& cam = scene.camera;
  const CatcherCamera cc = catcher_camera(cam);

  std::optional<ShadowCatcher> catcher;
  if (scene.floor.enabled) {
    CatcherSettings cs;
    cs.sun_samples = 1;
    cs.env_samples = s.floor_samples;
    cs.occlusion_distance = scene.floor.occlusion ? scene.floor.occlusion_distance : 1e-300;
    cs.seed = s.seed;
    const PathTracer* ptp = &pt;
    const Scene* sc = &scene;
    OcclusionFn occ = [ptp, sc](const Vec3& o, const Vec3& d, double t) {
      return sc->occluded(Ray{ptp->from_map(o), ptp->from_map(d)}, 0, t);
    };
    catcher.emplace(horizontal_plane(scene.floor.height), DiskLight{}, input, occ, cs);
  }

  ReferenceResult out;
  out.width = cam.width;
  out.height = cam.height;
  const std::size_t pixels = static_cast<std::size_t>(cam.width) * cam.height;
  out.linear.assign(pixels, Rgb(0, 0, 0));
  out.object.assign(pixels, ReferenceResult::kBackground);
  ProgressTracker tracker(progress, cam.height);
  tbb::parallel_for(tbb::blocked_range<int>(0, cam.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      if (tracker.cancelled()) return;
      for (int x = 0; x < cam.width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * cam.width + x;
        const Vec3 d = camera_ray(cc, x + 0.5, y + 0.5).normalized();
        const Ray ray{cam.position, d};
        SurfaceHit hit;
        int obj = -1;
        if (scene.intersect(ray, 0, kInf, &hit, &obj)) {
          out.object[i] = obj;
          const std::uint32_t seed = point_seed(s.seed, i);
          Pcg32 rng(seed);
          Rgb sum(0, 0, 0);
          for (int k = 0; k < s.samples; ++k) {
            // Each path through its own point of the pixel (Sobol, stratified), so the
            // reference is the pixel's average, as the tracer's sub-pixel samples are.
            const Vec2 u = sobol_2d(static_cast<std::uint32_t>(k), seed ^ 0x68e31da4u);
            const Vec3 dk = camera_ray(cc, x + u.x, y + u.y).normalized();
            SurfaceHit hk;
            int ok = -1;
            if (!scene.intersect(Ray{cam.position, dk}, 0, kInf, &hk, &ok)) {
              sum += pt.background(dk);  // floor pixels at the edge count as background
              continue;
            }
            sum += pt.path(Ray{cam.position, dk}, hk, ok, s, rng, seed, static_cast<std::uint32_t>(k));
          }
          out.linear[i] = sum * static_cast<float>(1.0 / s.samples);
          continue;
        }
        Rgb c = pt.background(d);
        if (catcher && d.z < 0 && cam.position.z > scene.floor.height) {
          Vec3 p = cam.position + d * ((scene.floor.height - cam.position.z) / d.z);
          p.z = scene.floor.height;
          out.object[i] = ReferenceResult::kFloor;
          c = composite_over_background(c, catcher->ratio(pt.to_map(p), point_seed(s.seed, i)));
        }
        out.linear[i] = c;
      }
      tracker.advance(1);
    }
  });
  tracker.throw_if_cancelled();
  tracker.finish();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

RegionError region_error(const std::vector<Rgb>& picture, const ReferenceResult& reference, int id) {
  const int w = reference.width, h = reference.height;
  if (picture.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h) ||
      reference.object.size() != picture.size() || reference.linear.size() != picture.size()) {
    throw Error(ErrorCode::kInvalidArgument, "region_error: the picture and the reference differ in size");
  }
  const auto object_at = [&](int x, int y) {
    return reference.object[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
  };
  RegionError e;
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      bool inside = true;
      for (int dy = -1; dy <= 1 && inside; ++dy)
        for (int dx = -1; dx <= 1 && inside; ++dx) inside = object_at(x + dx, y + dy) == id;
      if (!inside) continue;
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const double ref = luminance(reference.linear[i]);
      e.abs_diff += std::abs(luminance(picture[i]) - ref);
      e.reference += ref;
      ++e.pixels;
    }
  }
  return e;
}

}  // namespace ibl
