// Zonal (rotationally symmetric) kernels in spherical harmonics, by Funk–Hecke.
//
// A kernel f(t), t = cos of the angle between the lobe axis and ω, convolved with a map L,
//   (f * L)(r) = ∫ L(ω) f(r·ω) dω,
// multiplies every coefficient L_lm by the same factor per band (Funk–Hecke theorem):
//   Λ_l = 2π ∫_{-1}^{1} f(t) P_l(t) dt.
// Our kernels are normalised so that a constant map stays constant: Λ_0 = 1.
// The factors feed ShFilter::band_factors (sh.h).
//
// Energy: a zonal f is Σ_l sqrt((2l+1)/4π) Λ_l Y_l0 about its axis, so by Parseval
//   ∫ f² dω = Σ_l (2l+1)/(4π) Λ_l².
// "Energy captured by bands <= L" is Σ_{l<=L} (2l+1) Λ_l² divided by that full sum (4π ∫ f²).
#pragma once

#include <functional>
#include <vector>

namespace ibl {

struct GaussLegendreRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};
// The n-point Gauss–Legendre rule on [a, b] (exact for polynomials of degree <= 2n - 1).
// Nodes by Newton's method on P_n from Tricomi's initial guesses, to full double precision.
// Throws Error(kInvalidArgument) for n < 1 or a non-finite / empty interval.
GaussLegendreRule gauss_legendre(int n, double a = -1.0, double b = 1.0);

// Legendre polynomials P_0(t)..P_max_l(t) by Bonnet's recurrence.
std::vector<double> legendre_polynomials(int max_l, double t);

using ZonalKernel = std::function<double(double t)>;

// The general Funk–Hecke factors Λ_0..Λ_max_band of any kernel, by Gauss–Legendre quadrature
// on [-1, 0] and [0, 1] separately (`points` each; 0 chooses max_band + 64). Kernels with a
// kink or jump at t = 0 (the clamped ones) are smooth on each half, so this converges fast;
// a kernel that is a polynomial of degree d on each half is integrated exactly once
// 2·points - 1 >= d + max_band. No normalisation is applied: Λ_0 is whatever f gives.
// Throws Error(kInvalidArgument) for max_band < 0, points < 0 or an empty kernel.
std::vector<double> funk_hecke_factors(const ZonalKernel& f, int max_band, int points = 0);
// 4π ∫ f² dω = 8π² ∫_{-1}^{1} f(t)² dt, the full Σ_l (2l+1) Λ_l², by the same quadrature.
double funk_hecke_energy(const ZonalKernel& f, int points = 0);

// Ramamoorthi & Hanrahan 2001, eq. 8: the clamped cosine max(0, t) has
//   A_0 = π, A_1 = 2π/3, A_l = 0 for odd l > 1,
//   A_l = 2π (-1)^(l/2 - 1) / ((l + 2)(l - 1)) · l! / (2^l ((l/2)!)²) for even l,
// evaluated with the central-binomial ratio by its recurrence (no factorials: any l).
// Throws Error(kInvalidArgument) for l < 0.
double clamped_cosine_coefficient(int l);
// The diffuse map stores E/π (DESIGN.md §3): the factors A_l / π for bands 0..max_band
// (Λ_0 = 1). Equal to phong_factors(1, max_band).
std::vector<double> irradiance_factors(int max_band);

// Factors of the normalised Phong lobe f(t) = (n+1)/2π · max(0, t)^n, any real n >= 0
// (n = 0: the uniform hemisphere; n = 1: the clamped cosine / π):
//   Λ_l = (n+1) I_l,  I_l = ∫_0^1 t^n P_l(t) dt.
// Exact closed form (Gradshteyn & Ryzhik 7.126.2):
//   I_l = √π Γ(n+1) / (2^(n+1) Γ(1 + (n-l)/2) Γ((n+l+3)/2)),
// whose ratio at l and l-2 gives, by Γ(x+1) = xΓ(x), the recurrence used here:
//   Λ_0 = 1,  Λ_1 = (n+1)/(n+2),  Λ_l = Λ_{l-2} · (n - l + 2) / (n + l + 1).
// Each step multiplies by one correctly rounded ratio, so the relative error grows only like
// l·ε (no cancellation, no overflow): exact to ~1e-14 for n up to 1e6 and beyond and any l.
// For integer n the factors vanish from l = n+2 on in steps of 2 (t^n is a polynomial).
// Throws Error(kInvalidArgument) for non-finite or negative n, or max_band < 0.
std::vector<double> phong_factors(double n, int max_band);

// The highest band to keep for a Phong lobe: the smallest L such that |Λ_l| < threshold for
// every l > L. (|Λ_l| / |Λ_{l-2}| < 1 always, so each parity decays monotonically and the
// search stops once two consecutive factors are below.) About 3√n for threshold 0.01 and
// n >= 4 (DESIGN.md §4): 11 for n = 16, 48 for n = 256. At n = 1 it is 6 (Λ_6 = 1/64),
// although the first factor below 0.01 is already Λ_3 = 0 (the odd factors of the clamped
// cosine vanish, the even ones decay only like l^-2.5).
// Throws Error(kInvalidArgument) for a bad n or a threshold outside (0, 1].
int phong_band_limit(double n, double threshold = 0.01);

// Σ_l (2l+1) Λ_l² over all l for the Phong lobe, in closed form: 4π ∫ f² dω = 2(n+1)²/(2n+1).
double phong_energy(double n);
// The fraction of that captured by bands 0..max_band (0.992 for n = 1, max_band = 2).
double phong_energy_fraction(double n, int max_band);
// The smallest L whose bands 0..L capture at least `fraction` of the energy (about 2.1√n for
// 0.99). Throws Error(kInvalidArgument) for a fraction outside (0, 1).
int phong_energy_band(double n, double fraction = 0.99);

}  // namespace ibl
