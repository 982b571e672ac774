// Rule 8 of ibl/sun.h: the half-angle of the uniform disk whose texel rendering best matches
// a bright region's excess luminance, by least squares weighted by solid angle, over the
// disk's centre (a nuisance parameter near the centroid), radius and radiance (the radiance
// in closed form).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "ibl/envmap.h"
#include "light/sun_grid.h"
#include "sphere/frame.h"

namespace ibl::sun_detail {

class DiskFit {
 public:
  struct Texel {
    int x, y;
    double omega;
    double excess;    // luminance excess; 0 outside the region
    double distance;  // angle from the centroid to the texel centre
  };

  // `centre`: the region's centroid; `region_radius`: the largest angle from it to a region
  // texel centre; `window`: every texel a candidate disk can touch (fit_window);
  // `alpha_start`: the radius the search starts from (the region's spread).
  DiskFit(Grid& g, const Vec3& centre, double region_radius, std::vector<Texel> window,
          double alpha_start);

  // The fitted half-angle.
  double solve();

 private:
  std::array<double, 3> refine(const std::array<double, 3>& start, double* f_out);
  double eval(const std::array<double, 3>& q) { return objective(q[0], q[1], std::exp(q[2])); }
  double objective(double u, double v, double alpha);

  Grid& g_;
  Frame frame_;
  std::vector<Texel> window_;
  const Grid::Sub* sub_ = nullptr;
  double limit_ = 0, alpha_lo_ = 0, alpha_start_ = 0, max_reach_ = 0;
  int row0_ = 0;
  std::vector<double> cos_in_, cos_out_;
};

// The fit window about the centroid `d`: every texel a candidate disk (centre within `limit`
// of d, radius at most `limit`, limit = region_radius + the grid's largest texel reach) can
// touch, the region's `texels` carrying their luminance excess over `fill` (one per texel),
// the others 0. `layer` is scratch of the grid's size, all -1, and is left so.
std::vector<DiskFit::Texel> fit_window(const EnvMap& map, const Grid& g, const Vec3& d,
                                       double region_radius, const std::vector<std::size_t>& texels,
                                       const std::vector<Rgb>& fill, std::vector<int>& layer);

}  // namespace ibl::sun_detail
