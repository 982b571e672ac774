// Pixel footprints as ray cones (Akenine-Moller et al. 2019, "Texture level of detail
// strategies for real-time ray tracing", Ray Tracing Gems ch. 20; Akenine-Moller et al. 2021,
// "Improved shader and texture level of detail using ray cones", JCGT 10(1)): a camera ray
// stands for the cone of rays through its share of the pixel, of spread angle gamma (the
// pixel's angle over sqrt(samples), since the samples are stratified) and width t gamma at the
// distance t. What a mirror shows along the ray is the mean of the environment over the
// reflected cone, not its value on the axis: the sun's reflection on a sphere, a speck smaller
// than a pixel, then comes out right at one sample a pixel instead of aliasing.
#pragma once

#include <cmath>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/types.h"

namespace ibl {

// Spreads here are widths: the square root of the footprint's solid angle (a pixel of angle
// s is s wide); a footprint's cone has the same solid angle as the footprint, half-angle
// spread / sqrt(pi) (cone_half_angle), so a mean over it keeps the power that falls in it.
//
// A footprint of spread `spread` and width `width` (t spread) reflected off a surface of
// curvature `curvature` (1 / R; > 0 convex toward the ray, < 0 concave, 0 flat) at
// n.v = cos_theta: the normal turns by k s over a distance s on the surface, so the reflected
// direction by 2 k s; the footprint is width / cos_theta long in the plane of incidence and
// width across it, and across it the reflected direction turns by 2 k s cos_theta (only the
// normal's turn along n counts). The incoming directions' own spread is mirrored unchanged.
// So the reflected footprint is a rectangle of sides
//   along = spread + 2 k width / cos_theta  (in the plane of incidence)
//   across = spread + 2 k width cos_theta,
// long and thin at grazing angles (along / across ~ 1 / cos^2). A concave mirror focuses (a
// side can pass through 0); the magnitudes are taken.
struct ReflectedFootprint {
  double along = 0;
  double across = 0;
  double spread() const { return std::sqrt(along * across); }
  // Per-axis variance of directions over it, averaged over the two axes (a uniform
  // rectangle: side^2 / 12 each): what widens a lobe convolved with it.
  double variance() const { return (along * along + across * across) / 24.0; }
};
ReflectedFootprint reflected_footprint(double spread, double width, double curvature, double cos_theta);

// The half-angle of the cone of the same solid angle as a footprint of spread s: s / sqrt(pi)
// (small angles: pi a^2 = s^2).
double cone_half_angle(double spread);

// The mean radiance of background = residual + the split-off sun over a cone of directions,
// in the map's frame ("split first, then filter"):
//  - the residual's spots (find_spots: what texels over 16x its mean hold above that level, at
//    most kMaxSpots) and the sun exactly as the map holds them: every such texel, and every
//    texel where background and residual differ (the sun analysis' region), is a cap of its
//    own solid angle, and the cone takes excess x |cone n cap| / |cone| of it
//    (sphere/cap_moment.h: lens_solid_angle). This keeps their power whatever the cone's
//    size, and their shape where the cone is smaller;
//  - the rest from the level of its pyramid (2 x 2 box, prefilter/pyramid.h) whose texel
//    matches the cone's diameter, blended between the two around it (trilinear, as a mip map).
// A cone narrower than the map's texel gets background.lookup (bilinear), as without it.
// A reflected footprint (a rectangle, long at grazing angles) is cut along its length into
// m = ceil(along / across) squares (at most kMaxProbes), each read as the cone of its solid
// angle, and their means averaged: one round cone of the same area would be far too short
// along the plane of incidence and miss a sun that the pixel's reflections sweep over.
class FootprintLookup {
 public:
  // Keeps a reference to `background`, which must outlive the lookup. `residual` ==
  // `background` (the same map, or no sun split) gives no sun texels.
  FootprintLookup(const EnvMap& background, const EnvMap& residual);

  // The mean over the cone of half-angle `half_angle` about the unit w.
  Rgb mean(const Vec3& w, double half_angle) const;
  // The mean over the footprint f about w, `along` the unit direction of its long side
  // (orthogonal to w). *spot_share, if given, gets the share of the mean's luminance that
  // the sun's and the spots' texels make (the tracer refines a sample where they dominate:
  // a footprint linearised at its centre misjudges a speck's share near a silhouette).
  Rgb mean(const Vec3& w, const Vec3& along, const ReflectedFootprint& f, double* spot_share = nullptr) const;
  static constexpr int kMaxProbes = 32;

  std::size_t sun_texels() const { return sun_.size(); }

 private:
  static constexpr int kMaxSpots = 2048;
  static constexpr double kSpotRatio = 16.0;
  const EnvMap& background_;
  EnvMap smooth_;               // the residual without its spots' excess
  std::vector<EnvMap> levels_;  // smooth_'s coarser levels: element k is level k + 1
  double texel_angle_ = 0;      // pi / height: level 0's texel, along a meridian
  struct SunTexel {
    Vec3 direction;
    double radius;  // the cap of the texel's solid angle
    Rgb excess;     // background - residual
  };
  std::vector<SunTexel> sun_;
  double max_sun_radius_ = 0;
  // The texels of sun_ that a cone of half-angle `reach` about w can touch.
  void gather(const Vec3& w, double reach, std::vector<const SunTexel*>* out) const;
  // The mean over the cone (2 half_angle > the texel), its spots among `near`.
  // *spots gets the spots' part of it.
  Rgb cone_mean(const Vec3& w, double half_angle, const std::vector<const SunTexel*>& near, Rgb* spots) const;
};

}  // namespace ibl
