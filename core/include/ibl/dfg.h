// The split sum's second factor: the GGX BRDF's directional albedo as scale and bias of F0
// (Karis 2013, "Real shading in Unreal Engine 4", eq. 8), and the average albedo the
// multiple-scattering compensation needs (Kulla & Conty 2017, "Revisiting physically based
// shading at Imageworks"; Turquin 2019, "Practical multiple scattering compensation for
// microfacet models"), both for the BRDF of ggx.h: D, height-correlated G2 (as Cycles from
// Blender 4.0 on), Schlick's Fresnel with F90 = 1.
//
// For n.v = mu and roughness r (alpha = r^2), with Fc = (1 - v.h)^5,
//   A(mu, r) = int D G2 (1 - Fc) / (4 mu) dl,   B(mu, r) = int D G2 Fc / (4 mu) dl
// over l above the horizon, so that int f (n.l) dl = F0 A + B, and E = A + B is the albedo
// of the single-scattering lobe (F = 1). The average albedo is E_avg(r) = 2 int E(mu) mu dmu.
// Cycles compensates the energy single scattering loses by scaling its lobe by 1 / E and,
// for a Fresnel below 1, by (1 + F_ms (1 - E) / E) / (1 / E) with
//   F_ms = F_avg E_avg / (1 - F_avg (1 - E_avg)),  F_avg = F0 + (1 - F0) / 21
// (the cosine-weighted average of Schlick's F): multiscatter_specular() below.
#pragma once

#include <vector>

#include "ibl/envmap.h"

namespace ibl {

struct DirectionalAlbedo {
  double scale = 0;  // A
  double bias = 0;   // B
};

// A and B at one (mu, roughness) by Gauss-Legendre over the distribution of normals: with
// tan^2 theta_h = alpha^2 xi / (1 - xi), D (n.h) dw_h = dxi dphi / 2pi, so
//   int f (n.l) dl = (1 / 2pi) int int G2 F (v.h) / (mu n.h) dxi dphi,
// `points` nodes in xi and in phi (phi over the part of [0, pi] where l is above the horizon,
// the integrand being even in phi).
// mu is clamped to [1e-4, 1] and roughness to [kMinGgxRoughness, 1].
DirectionalAlbedo ggx_directional_albedo(double mu, double roughness, int points = 64);
// E_avg(r) by 32 Gauss-Legendre nodes in mu over ggx_directional_albedo.
double ggx_average_albedo(double roughness, int points = 64);

// The table a renderer reads: size x size texels, column i at mu = (i + 0.5) / size, row j
// at roughness r = (j + 0.5) / size (the texel centres, read bilinearly), as
// R = A, G = B, B = E_avg(r) (the same along each row).
struct DfgTable {
  int size = 0;
  std::vector<float> scale;    // A, row-major: [j * size + i]
  std::vector<float> bias;     // B
  std::vector<float> average;  // E_avg per row
  // The quadrature's error, estimated as the largest difference of any entry from the same
  // entry at twice the points.
  double quadrature_error = 0;
  int points = 0;
};

// Throws Error(kInvalidArgument) for a size outside [2, 1024] or points outside [8, 1024].
DfgTable make_dfg_table(int size = 32, int points = 32);
// make_dfg_table() with its defaults, made once per process on first use (thread-safe) and
// kept: what the tracers read, the same table the addon writes with ibl_dfg_write.
const DfgTable& shared_dfg_table();
// The table as an image of size x size (for an EXR: R = A, G = B, B = E_avg). Not an
// equirectangular map: EnvMap is used only as a float RGB image here.
EnvMap dfg_image(const DfgTable& table);
// A, B and E_avg read bilinearly from the table (clamped to its texel centres).
struct DfgSample {
  double scale = 0, bias = 0, average = 0;
};
DfgSample dfg_lookup(const DfgTable& table, double mu, double roughness);

// The reflected fraction of a unit radiance for F0 (F90 = 1): (F0 A + B) times the
// compensation above. Without it (compensate = false), F0 A + B.
double multiscatter_specular(const DfgSample& s, double f0, bool compensate = true);

}  // namespace ibl
