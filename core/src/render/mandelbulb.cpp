#include "render/mandelbulb.h"

#include <algorithm>
#include <cmath>

#include "ibl/error.h"
#include "ibl/limits.h"
#include "ibl/occlusion.h"

namespace ibl {

namespace {

// z -> z^p + q with z^p in spherical form (r^p, p theta, p phi; theta from +Z, phi around it),
// for any real power: the trigonometric form.
double distance_trigonometric(const MandelbulbParams& params, const Vec3& q) {
  Vec3 z = q;
  double dr = 1.0;
  double r = z.length();
  const double p = params.power;
  for (int i = 0; i < params.iterations && r <= params.bailout; ++i) {
    const double theta = std::acos(std::max(-1.0, std::min(1.0, z.z / std::max(r, 1e-300))));
    const double phi = std::atan2(z.y, z.x);
    dr = p * std::pow(r, p - 1.0) * dr + 1.0;
    const double rp = std::pow(r, p);
    const double st = std::sin(theta * p);
    z = Vec3(st * std::cos(phi * p), st * std::sin(phi * p), std::cos(theta * p)) * rp + q;
    r = z.length();
  }
  if (r <= 0) return 0;
  return 0.5 * std::log(r) * r / dr;
}

// cos and sin of k a from those of a, by the Chebyshev recurrence
// cos(j a) = 2 cos a cos((j-1) a) - cos((j-2) a), the same for sin: k - 1 multiply-adds.
void multiple_angle(double c, double s, int k, double* ck, double* sk) {
  double c_prev = 1, s_prev = 0, c_cur = c, s_cur = s;
  for (int j = 2; j <= k; ++j) {
    const double c_next = 2 * c * c_cur - c_prev, s_next = 2 * c * s_cur - s_prev;
    c_prev = c_cur;
    s_prev = s_cur;
    c_cur = c_next;
    s_cur = s_next;
  }
  *ck = c_cur;
  *sk = s_cur;
}

// The same map for an integer power, without trigonometry (the "triplex" polynomial form,
// White and Nylander 2009): cos theta = z / r, sin theta = rho / r, cos phi = x / rho,
// sin phi = y / rho (rho = |(x, y)|; phi = 0 on the axis, as atan2(0, 0)), their p-fold angles
// by multiple_angle and r^p by repeated products. It agrees with the trigonometric form to
// rounding (mandelbulb_test.cpp) at a fifth of its cost: the distance estimate was 85% of
// the Mandelbulb example's render.
double distance_polynomial(const MandelbulbParams& params, const Vec3& q, int p) {
  Vec3 z = q;
  double dr = 1.0;
  double r = z.length();
  for (int i = 0; i < params.iterations && r <= params.bailout; ++i) {
    const double rho = std::sqrt(z.x * z.x + z.y * z.y);
    const double inv_r = 1.0 / std::max(r, 1e-300);
    const double ct = std::max(-1.0, std::min(1.0, z.z * inv_r)), st = rho * inv_r;
    const double cf = rho > 0 ? z.x / rho : 1.0, sf = rho > 0 ? z.y / rho : 0.0;
    double ctp, stp, cfp, sfp;
    multiple_angle(ct, st, p, &ctp, &stp);
    multiple_angle(cf, sf, p, &cfp, &sfp);
    double rp_1 = 1.0;  // r^(p-1)
    for (int j = 1; j < p; ++j) rp_1 *= r;
    dr = p * rp_1 * dr + 1.0;
    const double rp = rp_1 * r;
    z = Vec3(stp * cfp, stp * sfp, ctp) * rp + q;
    r = z.length();
  }
  if (r <= 0) return 0;
  return 0.5 * std::log(r) * r / dr;
}

}  // namespace

double mandelbulb_distance(const MandelbulbParams& params, const Vec3& q) {
  const double p = params.power;
  if (p == std::floor(p) && p <= 64) return distance_polynomial(params, q, static_cast<int>(p));
  return distance_trigonometric(params, q);
}

MandelbulbShape::MandelbulbShape(const MandelbulbParams& params) : params_(params) {
  const Vec3& c = params.center;
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) ||
      !(params.scale > 0) || !std::isfinite(params.scale) || !(params.power >= 2) ||
      !std::isfinite(params.power) || params.iterations < 1 || params.max_steps < 1 ||
      !(params.epsilon > 0) || !std::isfinite(params.epsilon) || !(params.bailout > 1) ||
      !std::isfinite(params.bailout)) {
    throw Error(ErrorCode::kInvalidArgument,
                "mandelbulb: scale, epsilon > 0, power >= 2, bailout > 1, iterations and steps >= 1");
  }
  if (params.iterations > kMaxMandelbulbIterations || params.max_steps > kMaxMandelbulbSteps) {
    throw Error(ErrorCode::kInvalidArgument,
                "mandelbulb: iterations " + std::to_string(params.iterations) + " and max_steps " +
                    std::to_string(params.max_steps) + " must be at most " +
                    std::to_string(kMaxMandelbulbIterations) + " and " + std::to_string(kMaxMandelbulbSteps));
  }
  // The set lies inside |q| <= 1.2 for the usual powers; the margin keeps the estimate's
  // far-field error outside the surface.
  bound_radius_ = 1.5;
}

bool MandelbulbShape::intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const {
  const double s = params_.scale;
  // Fractal units: q = (p - center) / scale; the ray's t scales by the same factor.
  const Vec3 o = (ray.origin - params_.center) / s;
  const Vec3& d = ray.direction;
  double t0, t1;
  if (!intersect_sphere(Sphere{Vec3(0, 0, 0), bound_radius_}, o, d, &t0, &t1)) return false;
  const double lo = std::max(t0, t_min / s);
  const double hi = std::min(t1, t_max / s);
  if (!(lo < hi)) return false;
  double t = lo;
  const double eps = params_.epsilon;
  for (int step = 0; step < params_.max_steps && t < hi; ++step) {
    const double dist = mandelbulb_distance(params_, o + d * t);
    if (dist < eps) {
      if (t * s <= t_min) return false;
      const Vec3 q = o + d * t;
      // Central differences at a step of epsilon: the gradient of the estimate is the normal.
      const double h = eps;
      Vec3 g(mandelbulb_distance(params_, q + Vec3(h, 0, 0)) - mandelbulb_distance(params_, q - Vec3(h, 0, 0)),
             mandelbulb_distance(params_, q + Vec3(0, h, 0)) - mandelbulb_distance(params_, q - Vec3(0, h, 0)),
             mandelbulb_distance(params_, q + Vec3(0, 0, h)) - mandelbulb_distance(params_, q - Vec3(0, 0, h)));
      if (!(g.length() > 0) || !std::isfinite(g.length())) g = -d;
      Vec3 n = g.normalized();
      if (n.dot(d) > 0) n = -n;
      hit->t = t * s;
      hit->normal = n;
      hit->offset = 4.0 * eps * s;
      return true;
    }
    t += dist;
  }
  return false;
}

Bounds MandelbulbShape::bounds() const {
  Bounds b;
  const double r = bound_radius_ * params_.scale;
  b.extend(params_.center - Vec3(r, r, r));
  b.extend(params_.center + Vec3(r, r, r));
  return b;
}

}  // namespace ibl
