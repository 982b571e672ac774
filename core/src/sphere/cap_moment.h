// The first moments of spherical caps and of the lens where two caps overlap, in closed form:
//   M(R) = integral over R of w dw   (a vector; n.M(R) is R's cosine-weighted solid angle)
// for regions R on the unit sphere. By Stokes' theorem M(R) = (1/2) closed integral over the
// boundary of w x dw, with R on the left (the vector irradiance of Arvo 1995, "Applications of
// irradiance tensors to the simulation of non-Lambertian phenomena", eq. 11, for boundaries
// of great arcs; here the boundaries are small circles). For the circle of half-angle a about
// c, parametrised as w = cos a c + sin a (cos phi e1 + sin phi e2),
//   (1/2) int_{phi1}^{phi2} w x dw = (1/2) [ -cos a sin a (sin phi2 - sin phi1) e1
//                                           + cos a sin a (cos phi2 - cos phi1) e2
//                                           + sin^2 a (phi2 - phi1) c ],
// which over the whole circle gives the cap's pi sin^2 a c. The lens of caps A (c_a, a) and
// B (c_b, b) whose centres are g apart is bounded by A's arc inside B, phi in [-phi0, phi0]
// about the direction toward c_b, and B's arc inside A, with
//   cos phi0 = (cos b - cos a cos g) / (sin a sin g),  cos psi0 = (cos a - cos b cos g) / (sin b sin g)
// (the points on both circles), so
//   M(A n B) = sin^2 a phi0 c_a - cos a sin a sin phi0 e_a + sin^2 b psi0 c_b - cos b sin b sin psi0 e_b,
// e_a the unit direction from c_a toward c_b in the plane orthogonal to c_a, e_b the reverse.
//
// The lens's zeroth moment, its solid angle, follows from Gauss-Bonnet (area = 2 pi - the
// boundary's geodesic curvature integral - the exterior angles): A's arc has curvature cot a
// over the length 2 phi0 sin a, B's likewise, and each of the two corners the exterior angle
// gamma, the angle at the corner of the spherical triangle (c_a, c_b, corner), so
//   |A n B| = 2 (pi - gamma) - 2 phi0 cos a - 2 psi0 cos b,
//   cos gamma = (cos g - cos a cos b) / (sin a sin b)
// (computed as 2 phi0 (1 - cos a) + 2 psi0 (1 - cos b) minus twice the triangle's excess,
// which does not cancel for small caps: cap_moment.cpp)
// (the same result as Mazonka 2012, "Solid angle of conical surfaces, polyhedral cones, and
// intersecting spherical caps", eq. 36).
#pragma once

#include "ibl/types.h"

namespace ibl {

// pi sin^2(a) c for a cap of half-angle a in [0, pi] about the unit axis c.
Vec3 cap_moment(const Vec3& axis, double half_angle);

// M(A n B) for caps of unit axes c_a, c_b and half-angles a, b in [0, pi/2]: zero when they are
// apart, the smaller cap's moment when one holds the other.
Vec3 lens_moment(const Vec3& axis_a, double a, const Vec3& axis_b, double b);

// 2 pi (1 - cos a): the solid angle of a cap of half-angle a, without cancellation at small a.
double cap_solid_angle(double half_angle);

// |A n B|, the solid angle of the lens, for half-angles a, b in [0, pi/2]: zero when the caps
// are apart, the smaller cap's solid angle when one holds the other.
double lens_solid_angle(const Vec3& axis_a, double a, const Vec3& axis_b, double b);

}  // namespace ibl
