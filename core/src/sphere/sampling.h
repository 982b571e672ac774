// Direction samplers. Each maps a point u in [0, 1)^2 to a unit direction and states its
// pdf with respect to solid angle.
#pragma once

#include "ibl/types.h"

namespace ibl {

// Uniform on the sphere: z = 1 - 2 u1, phi = 2pi u2. pdf = 1 / 4pi.
Vec3 sample_uniform_sphere(const Vec2& u);
constexpr double pdf_uniform_sphere() { return 1.0 / kFourPi; }

// Uniform inside the cone of half-angle theta_max around `axis` (unit): the Global
// Illumination Compendium (Dutre 2003), formula 34: phi = 2pi u1,
// cos theta = 1 - u2 (1 - cos theta_max). pdf = 1 / (2pi (1 - cos theta_max)) inside, 0 outside.
// The frame around the axis is Duff et al. 2017, so every axis works.
// Takes 1 - cos theta_max (the seed's `extent`) so tiny suns keep their precision.
Vec3 sample_uniform_cone(const Vec3& axis, double one_minus_cos_max, const Vec2& u);
double pdf_uniform_cone(double one_minus_cos_max);

// Cosine-weighted hemisphere around the unit normal n (Malley's method in polar form):
// phi = 2pi u1, cos theta = sqrt(1 - u2). pdf = cos theta / pi for cos theta > 0.
Vec3 sample_cosine_hemisphere(const Vec3& n, const Vec2& u);
double pdf_cosine_hemisphere(double cos_theta);

// The normalised Phong lobe (n+1)/2pi cos^n theta around the unit `axis` (a reflection
// vector): phi = 2pi u1, cos theta = u2^(1/(n+1)). pdf = (n+1)/2pi cos^n theta for
// cos theta > 0, exponent >= 0. Exponent 0 is the uniform hemisphere.
Vec3 sample_phong_lobe(const Vec3& axis, double exponent, const Vec2& u);
double pdf_phong_lobe(double cos_theta, double exponent);

}  // namespace ibl
