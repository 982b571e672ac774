#include "render/principled.h"

#include <algorithm>
#include <cmath>

#include "ibl/ggx.h"
#include "ibl/lobe.h"

namespace ibl {

PrincipledPoint principled_point(const Material& m, double mu, const DfgTable& table) {
  PrincipledPoint p;
  p.mirror = m.is_mirror();
  const double r = p.mirror ? kMinGgxRoughness : m.roughness;
  p.alpha = ggx_alpha(r);
  p.mu = std::clamp(mu, 1e-4, 1.0);
  const DfgSample s = dfg_lookup(table, p.mu, r);
  const double q = (m.ior - 1) / (m.ior + 1);
  const double f0_d = std::min(1.0, q * q);
  const double diel = multiscatter_specular(s, f0_d);
  const double uncompensated_floor = 1e-12;
  for (int c = 0; c < 3; ++c) {
    const double f0 = f0_d + m.metallic * (m.albedo[c] - f0_d);
    const double with = multiscatter_specular(s, f0, true);
    const double without = multiscatter_specular(s, f0, false);
    p.f0[c] = static_cast<float>(f0);
    p.specular_albedo[c] = static_cast<float>(with);
    p.compensation[c] = static_cast<float>(without > uncompensated_floor ? with / without : 1.0);
    p.diffuse_weight[c] = static_cast<float>((1 - m.metallic) * m.albedo[c] * std::max(0.0, 1 - diel));
  }
  return p;
}

Rgb principled_eval(const PrincipledPoint& p, const Vec3& n, const Vec3& v, const Vec3& l) {
  const double nl = n.dot(l);
  if (nl <= 0) return Rgb(0, 0, 0);
  Rgb out = p.diffuse_weight * static_cast<float>(nl / kPi);
  if (p.mirror) return out;
  // f (n.l) = D G2 F / (4 mu): the n.l of the BRDF's denominator cancels.
  const double spec = ggx_brdf_no_fresnel(p.alpha, n, l, v) * nl;
  if (!(spec > 0)) return out;
  Vec3 h = l + v;
  const double len = h.length();
  const double vh = len > 0 ? std::max(0.0, v.dot(h) / len) : 0.0;
  for (int c = 0; c < 3; ++c) {
    out[c] += static_cast<float>(p.compensation[c] * spec * schlick_fresnel(p.f0[c], vh));
  }
  return out;
}

Vec3 frostbite_direction(const Vec3& n, const Vec3& r, double alpha) {
  const double s = 1 - alpha;
  const double f = s * (std::sqrt(s) + alpha);
  const Vec3 d = n + (r - n) * f;
  const double len = d.length();
  return len > 0 ? d * (1.0 / len) : r;
}

}  // namespace ibl
