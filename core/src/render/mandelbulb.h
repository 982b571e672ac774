// The Mandelbulb (White and Nylander 2009), a distance-estimated fractal traced by sphere
// tracing (Hart 1996, "Sphere tracing: a geometric method for the antialiased ray tracing of
// implicit surfaces"). Its normals are fractal: the case where a prefiltered lookup by the
// normal meets detail far finer than any lobe.
#pragma once

#include "ibl/shape.h"

namespace ibl {

struct MandelbulbParams {
  Vec3 center{0, 0, 0};
  double scale = 1;       // world units per fractal unit (the set fits in radius ~1.2)
  double power = 8;       // the exponent p of z -> z^p + c
  int iterations = 12;    // of the escape-time loop
  double bailout = 2;     // |z| beyond this escapes
  int max_steps = 512;    // sphere-tracing steps per ray
  // Surface threshold in fractal units: a ray stops where the distance estimate falls below
  // epsilon (the detail resolved; smaller is finer and slower).
  double epsilon = 2e-4;
};

// The distance estimate at q (fractal units): 0.5 |z| log|z| / |dz| (the Hubbard-Douady
// potential's estimate for z -> z^p + c, with |dz| = p |z|^(p-1) |dz| + 1 per step, in the
// triplex algebra's spherical form). A lower bound on the distance to the set, up to the
// estimate's usual factor.
double mandelbulb_distance(const MandelbulbParams& params, const Vec3& q);

class MandelbulbShape final : public Shape {
 public:
  // Throws Error(kInvalidArgument) for a scale <= 0, power < 2, iterations < 1, steps < 1,
  // epsilon <= 0 or non-finite values.
  explicit MandelbulbShape(const MandelbulbParams& params);
  // Sphere tracing from the ray's entry into the bounding sphere: advance by the distance
  // estimate until it is below epsilon (a hit) or the ray leaves the sphere or runs out of
  // steps (a miss). The normal is the normalised central-difference gradient of the estimate
  // at a step of epsilon. hit->offset is 4 epsilon (world units), so a ray leaving the
  // surface starts outside the threshold shell.
  bool intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const override;
  // At most max_steps distance estimates of `iterations` loop bodies each (about a quarter
  // of a sphere test per body).
  double ray_cost() const override { return 0.25 * params_.max_steps * params_.iterations; }
  Bounds bounds() const override;
  ShapeKind kind() const override { return ShapeKind::kMandelbulb; }
  const MandelbulbParams& params() const { return params_; }

 private:
  MandelbulbParams params_;
  double bound_radius_;  // fractal units
};

}  // namespace ibl
