// The Principled material (scene.h) as both tracers shade it: Blender 4.x's Principled BSDF
// without transmission, coat, sheen or subsurface.
//
// For the view direction v (n.v = mu), base colour c, metallic m, roughness r (alpha = r^2)
// and F0_d = ((ior - 1) / (ior + 1))^2, F0 = F0_d + m (c - F0_d) per channel, the BRDF times
// n.l toward the light direction l is
//   f(l) (n.l) = W_d (n.l) / pi  +  C(mu, F0) D(h) G2(l, v) F(v.h) / (4 mu)
// (ggx.h: D, height-correlated G2, Schlick's F), with
//   C(mu, F0) = 1 + F_ms (1 - E) / E, Cycles' energy compensation of the single-scattering
//     lobe (dfg.h, multiscatter_specular), E = A + B the lobe's albedo at (mu, r);
//   W_d = (1 - m) c (1 - S(mu, F0_d)), the diffuse laid under the dielectric specular and
//     weighted by 1 - its albedo S = (F0 A + B) C, as Cycles 4.x layers them.
// So the specular part's albedo is exactly S(mu, F0), the split sum's second factor, and the
// whole material's integral against a constant unit radiance is W_d + S(mu, F0).
// A mirror (roughness below kMinGgxRoughness) keeps W_d and reflects the delta at r with
// weight S(mu, F0) at r = kMinGgxRoughness (the table's first row: Schlick's F at mu to
// within the table's error).
// Blender 3.x differs (separable G, no compensation, the diffuse beside the specular, Burley's
// diffuse, IOR 1.45): the tracers model 4.x only.
#pragma once

#include "ibl/dfg.h"
#include "ibl/scene.h"
#include "ibl/types.h"

namespace ibl {

// What a Principled material needs at one shading point, from its material and mu.
struct PrincipledPoint {
  double alpha = 0;      // r^2 (kMinGgxRoughness^2 for a mirror)
  double mu = 0;         // n.v clamped to [1e-4, 1]
  bool mirror = false;
  Rgb f0;                // per channel
  Rgb compensation;      // C(mu, F0) per channel
  Rgb specular_albedo;   // S(mu, F0) = (F0 A + B) C: the specular lobe's albedo
  Rgb diffuse_weight;    // W_d
};

// The point for material `m` (Principled) seen at n.v = mu, from `table`.
PrincipledPoint principled_point(const Material& m, double mu, const DfgTable& table);

// f(l) (n.l) for unit n, v (toward the viewer) and l (toward the light); 0 below the
// horizon of l. The mirror's delta is not in it: only its diffuse part.
Rgb principled_eval(const PrincipledPoint& p, const Vec3& n, const Vec3& v, const Vec3& l);

// Lagarde & de Rousiers 2014 (Moving Frostbite to PBR, section 4.9.3): the direction the
// GGX map is read at, normalize(n + f (r - n)) with f = s (sqrt(s) + alpha), s = 1 - alpha:
// the mirror direction r for a smooth lobe, pulled toward n as the lobe widens (the split
// sum's peak moves there at grazing angles). docs/splitsum_error.csv measures it.
Vec3 frostbite_direction(const Vec3& n, const Vec3& r, double alpha);

}  // namespace ibl
