#include "prefilter/spots.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "ibl/equirect.h"
#include "ibl/error.h"
#include "prefilter/texel_kernel.h"

namespace ibl {

SpotSplit split_spots(const EnvMap& map, int max_spots, double ratio) {
  if (max_spots < 0 || !(ratio >= 1.0)) {
    throw Error(ErrorCode::kInvalidArgument, "split_spots: max_spots must be >= 0 and ratio >= 1");
  }
  SpotSplit out;
  out.residual = map;
  out.spot_energy = Rgb(0, 0, 0);
  if (max_spots == 0) return out;

  std::vector<float> lum(map.texel_count());
  double mean = 0;
  for (int y = 0; y < map.height(); ++y) {
    double row = 0;
    for (int x = 0; x < map.width(); ++x) {
      const double l = luminance(map.at(x, y));
      lum[static_cast<std::size_t>(y) * map.width() + x] = static_cast<float>(l);
      row += l;
    }
    mean += row * map.texel_solid_angle(y);
  }
  mean /= kFourPi;
  double clamp = ratio * mean;
  if (lum.size() > static_cast<std::size_t>(max_spots)) {
    std::vector<float> sorted = lum;
    std::nth_element(sorted.begin(), sorted.begin() + max_spots, sorted.end(), std::greater<float>());
    clamp = std::max(clamp, static_cast<double>(sorted[static_cast<std::size_t>(max_spots)]));
  }
  out.clamp_luminance = clamp;
  if (!(clamp > 0.0)) return out;  // a black map has no spots

  double energy[3] = {0, 0, 0};
  for (int y = 0; y < map.height(); ++y) {
    const double omega = map.texel_solid_angle(y);
    for (int x = 0; x < map.width(); ++x) {
      const double l = lum[static_cast<std::size_t>(y) * map.width() + x];
      if (l <= clamp || static_cast<int>(out.spots.size()) >= max_spots) continue;
      const Rgb c = map.at(x, y);
      const Rgb kept = c * static_cast<float>(clamp / l);
      const Rgb excess = c - kept;
      out.residual.set(x, y, kept);
      out.spots.push_back({x, y, excess});
      for (int k = 0; k < 3; ++k) energy[k] += excess[k] * omega;
    }
  }
  out.spot_energy = Rgb(static_cast<float>(energy[0]), static_cast<float>(energy[1]),
                        static_cast<float>(energy[2]));
  return out;
}

namespace {

struct SpotGeometry {
  double theta, cos_t, sin_t, phi, omega;
};

SpotGeometry spot_geometry(const Spot& s, int w, int h, Convention c) {
  SpotGeometry g;
  g.theta = kPi * (s.y + 0.5) / h;
  g.cos_t = std::cos(g.theta);
  g.sin_t = std::sin(g.theta);
  g.phi = detail::column_azimuth(c == Convention::kBlender, (s.x + 0.5) / w);
  g.omega = texel_solid_angle(w, h, s.y);
  return g;
}

}  // namespace

void add_spots(EnvMap& out, const std::vector<Spot>& spots, int sw, int sh, const Lobe& lobe,
               double fraction, const std::function<bool()>& keep_going) {
  if (spots.empty()) return;
  if (lobe.kind == Lobe::Kind::kMirror) {
    throw Error(ErrorCode::kInvalidArgument, "add_spots: the mirror lobe has no spread");
  }
  const int wo = out.width(), ho = out.height();
  const int m = std::max(1, detail::subsamples_for(lobe, sh));
  // The support widened by one source texel (the spot is a texel, not a point) and by one
  // output texel (output centres are tested, not their areas).
  const double omc = lobe.support_one_minus_cos(fraction);
  const double theta_c = std::acos(std::clamp(1.0 - omc, -1.0, 1.0)) +
                         std::hypot(kPi / sh, kTwoPi / sw) + std::hypot(kPi / ho, kTwoPi / wo);
  const double t_c = std::cos(std::min(kPi, theta_c));
  const bool blender = out.convention() == Convention::kBlender;
  const double dphi_o = kTwoPi / wo;

  // Parallel over output rows: each row visits every spot whose cone reaches it. Bands of
  // 32 rows, so a cancel is seen between them (a full-resolution map with hundreds of spots
  // takes seconds).
  constexpr int kBand = 32;
  for (int y0 = 0; y0 < ho; y0 += kBand) {
  if (keep_going && !keep_going()) throw Error(ErrorCode::kCancelled, "cancelled by the progress callback");
  tbb::parallel_for(y0, std::min(ho, y0 + kBand), [&](int yo) {
    const double theta_o = kPi * (yo + 0.5) / ho;
    const double cos_o = std::cos(theta_o), sin_o = std::sin(theta_o);
    for (const Spot& s : spots) {
      const SpotGeometry g = spot_geometry(s, sw, sh, out.convention());
      const double half = detail::cone_half_width(cos_o, sin_o, g.cos_t, g.sin_t, t_c);
      if (half < 0.0) continue;
      // Output column whose azimuth is the spot's, then the columns within `half` of it.
      const double s_spot = blender ? 0.5 - g.phi / kTwoPi : g.phi / kTwoPi;
      const double centre = s_spot * wo - 0.5;
      const int reach = std::min(wo / 2 + 1, static_cast<int>(std::ceil(half / dphi_o + 0.5)));
      const int x0 = static_cast<int>(std::floor(centre)) - reach;
      const int count = std::min(wo, 2 * reach + 2);
      for (int i = 0; i < count; ++i) {
        int x = (x0 + i) % wo;
        if (x < 0) x += wo;
        const double phi_o = detail::column_azimuth(blender, (x + 0.5) / wo);
        // The spot texel's kernel weight seen from output direction (theta_o, phi_o).
        const double k = detail::texel_weight(lobe, g.theta, kPi / sh, g.phi - phi_o, kTwoPi / sw,
                                              cos_o, sin_o, m, g.omega);
        if (k <= 0.0) continue;
        out.set(x, yo, out.at(x, yo) + s.excess * static_cast<float>(k));
      }
    }
  });
  }
}

}  // namespace ibl
