// The error model: how far a prefiltered map read back by EnvMap::lookup can stray from the
// exact texel sum, predicted before the map is made (auto's width) and stated when the
// accuracy check is off.
//
// Why a point source: the exact texel sum of one bright texel of power P (excess radiance
// x solid angle) at direction s is P k(r . s), the lobe's own kernel (lobe.h). A map stores
// that at its texel centres and the lookup reads between them; the difference is the
// read-back error of a point, the sharpest thing a map can hold at any input size. So the
// model evaluates it, for the actual output grid, the actual spot and the lookup's own rule
// (lookup_footprint, equirect.h: bilinear, the seam's wrap, the blend toward the pole):
//   E(s) = max over r near s (and across the horizon r . s = 0, where k has a kink for
//          small n) of |lookup of k(. s) - k(r . s)| / k(1)
// and the map's predicted error is max over the brightest clusters i of c_i E(s_i), with the
// concentration c_i = P_i k(1) / peak, the share of the map's peak the cluster makes. A
// sun's disk or a lamp's panel is smoother than a point, so this leans high for them.
//
// The spot-free rest (the residual, at most 16x the mean radiance) is no point: a bright sky
// or a wall. It adds (1 - c_max) times the smooth model the prefilter used before, fitted on
// sunrise.exr (0.09 h / sigma for lobes with a kink, 0.45 (h / sigma)^2 for the rest).
// Calibrated on the eight blender-data maps and on synthetic suns at 512 to 4096 wide and
// every elevation (docs/accuracy.md).
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ibl/convention.h"
#include "ibl/envmap.h"
#include "ibl/equirect.h"
#include "ibl/lobe.h"
#include "ibl/map_reader.h"
#include "ibl/types.h"
#include "prefilter/spots.h"

namespace ibl {

// Spots merged into points: each cluster holds the spots within `radius` (radians) of its
// brightest one, at their luminance-power-weighted mean direction; at most `max_clusters`,
// brightest first. power = sum of luminance(excess) x texel solid angle.
struct PointSource {
  Vec3 dir;
  double power = 0;
};
std::vector<PointSource> spot_clusters(const std::vector<Spot>& spots, int source_width, int source_height,
                                       Convention c, double radius, int max_clusters);

// A point's kernel around s, normalised to 1 at s, as a width x height map holds it at its
// texel centres and `reader` reads it back: bilinear by lookup()'s own rule
// (lookup_footprint), cubic by the B-spline of the map's coefficients (bspline_map.h). Not
// thread-safe (it caches the pole rows' means).
class PointMap {
 public:
  PointMap(const Lobe& lobe, Convention c, int width, int height, const Vec3& s,
           Reader reader = Reader::kBilinear);
  double exact(const Vec3& r) const { return shape(r.dot(s_)); }
  double read(const Vec3& r);  // bilinear only
  double error(const Vec3& r) { return std::fabs(read(r) - exact(r)); }
  // The largest error over `dirs`, read by the map's reader.
  double max_error(const std::vector<Vec3>& dirs);

 private:
  double shape(double t) const;
  double texel(int x, int y) const;
  double row(const LookupFootprint& f, int y, bool pole);
  double max_cubic_error(const std::vector<Vec3>& dirs) const;
  Lobe lobe_;
  Convention c_;
  int w_, h_;
  Vec3 s_;
  double k1_;
  Reader reader_;
  double top_ = -1, bottom_ = -1;
};

// E(s) above, for a map of width x height (width / 2 rows) in convention c.
double point_readback_error(const Lobe& lobe, Convention c, int width, int height, const Vec3& s,
                            Reader reader = Reader::kBilinear);

// What the model needs of the source, computed once per prefilter call.
struct ReadbackModel {
  std::vector<Spot> spots;        // the split-off spots (spots.h)
  int source_width = 0, source_height = 0;
  Convention convention = Convention::kBlender;
  double residual_mean = 0;       // solid-angle mean luminance of the spot-free map
  Reader reader = Reader::kBilinear;  // how the maps will be read
  // Per (lobe name, width): each cluster's k(1) P and E(s) (predict_readback). Not
  // thread-safe: one prefilter call asks from its own thread.
  mutable std::map<std::pair<std::string, int>, std::vector<std::pair<double, double>>> cache;
};

// The model of a source and its spot split (the spots and the residual's mean): `residual`
// is the spot-free map (split.residual, or the map after to_spot_free).
ReadbackModel make_readback_model(const EnvMap& residual, const SpotSplit& split,
                                  Reader reader = Reader::kBilinear);

// The predicted largest read-back error of `lobe`'s map at `width`, relative to `peak`, the
// map's peak luminance (<= 0: estimated as the brightest cluster's k(1) P + the residual's
// mean, for choosing a width before the map exists): spots + rest.
struct ReadbackPrediction {
  double spots = 0;          // max over clusters of c_i E(s_i)
  double rest = 0;           // (1 - c_max) x the smooth model
  double concentration = 0;  // c_max
  double total() const { return spots + rest; }
};
ReadbackPrediction predict_readback(const ReadbackModel& model, const Lobe& lobe, int width, double peak);
inline double predicted_readback_error(const ReadbackModel& model, const Lobe& lobe, int width, double peak) {
  return predict_readback(model, lobe, width, peak).total();
}

}  // namespace ibl
