// The GGX (Trowbridge-Reitz) microfacet BRDF as Blender's Principled BSDF uses it: the
// distribution, Smith's shadowing, Schlick's Fresnel, and the sampler of visible reflection.
//
// Roughness r in [0, 1] is the artist's; the distribution's width is alpha = r^2 (Burley
// 2012, section 5.4; Blender's Principled BSDF squares it the same way). Angles are cosines
// to the shading normal. Walter et al. 2007, "Microfacet models for refraction through
// rough surfaces" (EGSR), eqs. 33-34 for D and Lambda; Heitz 2014, "Understanding the
// masking-shadowing function in microfacet-based BRDFs" (JCGT 3(2)), eq. 99 for the
// height-correlated G2, which Cycles uses from Blender 4.0 on (3.x multiplied two G1).
#pragma once

#include "ibl/types.h"

namespace ibl {

// alpha = r^2, with r clamped to [0, 1].
double ggx_alpha(double roughness);

// D(h) = alpha^2 / (pi ((alpha^2 - 1) cos^2 + 1)^2), cos = n.h; 0 for cos <= 0. Normalised
// so that the projected microfacet area integrates to one: int D(h) (n.h) dw_h = 1.
double ggx_d(double alpha, double cos_h);

// Smith's Lambda(w) = (sqrt(1 + alpha^2 tan^2) - 1) / 2 for the direction at cos to n.
double ggx_lambda(double alpha, double cos_theta);
// Masking of one direction: G1 = 1 / (1 + Lambda).
double ggx_g1(double alpha, double cos_theta);
// Height-correlated masking-shadowing: G2 = 1 / (1 + Lambda(i) + Lambda(o)) (Heitz 2014).
double ggx_g2(double alpha, double cos_i, double cos_o);

// Schlick's Fresnel F = F0 + (1 - F0) (1 - cos)^5, cos = v.h.
double schlick_fresnel(double f0, double cos_vh);

// The specular BRDF without Fresnel, f = D G2 / (4 |n.i| |n.o|), for unit n, i (toward the
// light) and o (toward the viewer); 0 below either horizon.
double ggx_brdf_no_fresnel(double alpha, const Vec3& n, const Vec3& i, const Vec3& o);

// Sampling the reflected direction through the distribution of normals (Walter et al. 2007,
// eq. 35: cos^2 theta_h = (1 - u2) / (1 + (alpha^2 - 1) u2), phi = 2 pi u1) and mirroring o
// about the sampled h: l = 2 (o.h) h - o. Its pdf over solid angle is
//   p(l) = D(h) (n.h) / (4 |o.h|),  h = +-(o + l) / |o + l| on n's side,
// which may place l below the horizon (the caller weights such samples 0).
Vec3 sample_ggx_reflection(double alpha, const Vec3& n, const Vec3& o, const Vec2& u);
double pdf_ggx_reflection(double alpha, const Vec3& n, const Vec3& o, const Vec3& l);

}  // namespace ibl
