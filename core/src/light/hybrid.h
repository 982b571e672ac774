// Hybrid diffuse irradiance: the dominant light as an analytic uniform disk plus the
// prefiltered diffuse map of the residual (sun.h). Units of DESIGN.md section 3: the result
// is E / pi, what a white Lambertian surface reflects.
//
// The residual holds no sun, so its diffuse map is smooth and cheap to store at low
// resolution; the sun's part is exact at any normal, including normals that see the disk
// only partly above their horizon.
#pragma once

#include "ibl/light.h"
#include "ibl/prefilter.h"
#include "ibl/sun.h"

namespace ibl {

// Integral over a spherical cap of angular radius `half_angle` of max(0, n . w) dw, when the
// cap's centre makes the angle beta (cos_beta = n . centre) with the normal n. The irradiance
// of a uniform disk of radiance L is L times this.
//   - Cap fully above the horizon (beta <= pi/2 - alpha): pi sin^2(alpha) cos(beta).
//   - Fully below (beta >= pi/2 + alpha): 0.
//   - Straddling: the closed form for a spherical luminaire cut by the horizon (J. Snyder,
//     "Area light sources for real-time graphics", Microsoft Research MSR-TR-96-11, 1996;
//     the expression of the sphere and disk illuminance in S. Lagarde and C. de Rousiers,
//     "Moving Frostbite to physically based rendering", SIGGRAPH 2014 course notes,
//     section 4.7.2), with x = cot(alpha), y = -x cot(beta):
//       sin^2(alpha) (cos(beta) acos(y) - x sin(beta) sqrt(1 - y^2))
//         + atan(sin(beta) sqrt(1 - y^2) / x).
// alpha in [0, pi/2); alpha = 0 returns 0 (use disk_irradiance for the point-light limit).
double cap_cosine_integral(double cos_beta, double half_angle);

// Irradiance E(n) (not divided by pi) of a uniform disk light at normal n: the disk's
// radiance E_sun / (2 pi (1 - cos alpha)) times cap_cosine_integral, per channel. The disk is
// defined by light.half_angle (light.extent is not read, so the two cannot disagree); below
// 1e-7 rad, the point-light limit E_sun max(0, n . d).
Rgb disk_irradiance(const DiskLight& light, const Vec3& normal);

struct HybridSettings {
  // How the residual's diffuse map is made. The residual has no sun, so the pyramid is
  // accurate at low resolution; the verification against the exact sum is left to the caller.
  PrefilterSettings prefilter = [] {
    PrefilterSettings s;
    s.method = Method::kPyramid;
    s.verify = false;
    return s;
  }();
};

struct HybridIrradiance {
  bool has_sun = false;
  DiskLight sun;              // used only if has_sun
  EnvMap residual_diffuse;    // E / pi of the residual
  AccuracyReport report;      // the residual's prefilter report

  // E / pi at unit normal n: the residual's diffuse map (bilinear lookup) plus the sun's
  // disk_irradiance / pi.
  Rgb at(const Vec3& normal) const;
  // The same at the texel centres of a width x height map in the residual's convention.
  EnvMap render(int width, int height) const;
};

// Prefilters analysis.residual for the diffuse lobe and keeps analysis.sun if has_sun.
// Throws Error as prefilter does; cancellable.
HybridIrradiance make_hybrid_irradiance(const SunAnalysis& analysis, const HybridSettings& settings = {},
                                        const ProgressFn& progress = {});

}  // namespace ibl
