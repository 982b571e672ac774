#include "prefilter/probe_set.h"

#include <algorithm>
#include <cmath>

#include "ibl/equirect.h"
#include "prefilter/readback_model.h"
#include "sphere/frame.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"

namespace ibl {

const char* probe_site_name(ProbeSite site) {
  switch (site) {
    case ProbeSite::kUniform: return "uniform";
    case ProbeSite::kSpot: return "spot";
    case ProbeSite::kCurvature: return "curvature";
    case ProbeSite::kPole: return "pole";
    case ProbeSite::kSeam: return "seam";
    case ProbeSite::kHorizon: return "horizon";
    case ProbeSite::kTruncation: return "truncation";
  }
  return "unknown";
}

std::vector<Vec3> brightest_directions(const EnvMap& map, int count, double min_separation) {
  std::vector<Vec3> out;
  if (map.empty() || count <= 0) return out;
  // The brightest candidates, enough for `count` separated ones on maps whose lamps cover
  // many texels, kept in a bounded min-heap (no copy of a 16k map's texels).
  struct Hot { float lum; int x, y; };
  const auto dimmer = [](const Hot& a, const Hot& b) { return a.lum > b.lum; };
  const std::size_t keep = std::min<std::size_t>(map.texel_count(), static_cast<std::size_t>(count) * 256);
  std::vector<Hot> heap;
  heap.reserve(keep + 1);
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const float l = static_cast<float>(luminance(map.at(x, y)));
      if (!(l > 0.0f) || (heap.size() == keep && !(l > heap.front().lum))) continue;
      heap.push_back({l, x, y});
      std::push_heap(heap.begin(), heap.end(), dimmer);
      if (heap.size() > keep) {
        std::pop_heap(heap.begin(), heap.end(), dimmer);
        heap.pop_back();
      }
    }
  }
  std::sort(heap.begin(), heap.end(), dimmer);  // brightest first
  const double cos_sep = std::cos(min_separation);
  for (const Hot& h : heap) {
    if (static_cast<int>(out.size()) >= count) break;
    const Vec3 d = map.texel_direction(h.x, h.y);
    bool far = true;
    for (const Vec3& c : out) far = far && c.dot(d) < cos_sep;
    if (far) out.push_back(d);
  }
  return out;
}

namespace {

// Direction of image position (s, t) of `m`, t clamped inside the sphere.
Vec3 at_image(const EnvMap& m, double s, double t) {
  return image_to_direction(m.convention(), s - std::floor(s), std::clamp(t, 0.0, 1.0));
}

// Spherical Fibonacci points (Keinert et al. 2015, "Spherical Fibonacci Mapping"): point i of
// n at z = 1 - (2i + 1)/n, azimuth 2 pi i / golden ratio; equal-area strata, so n probes
// cover the sphere with no cluster and no hole. A seeded rotation about z and a seeded
// offset in z vary the set between seeds.
void add_uniform(ProbeSet& set, int n, Pcg32& rng) {
  const double golden = 0.5 * (1.0 + std::sqrt(5.0));
  const double offset = rng.next_double();
  const double spin = kTwoPi * rng.next_double();
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * (i + offset)) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = kTwoPi * std::fmod(i / golden, 1.0) + spin;
    set.add(Vec3(r * std::cos(phi), r * std::sin(phi), z), ProbeSite::kUniform);
  }
}

void add_spots(ProbeSet& set, const EnvMap& source, const EnvMap& out, const Lobe& lobe, int n,
               Pcg32& rng) {
  const double texel = kTwoPi / out.width();
  // Centres: the brightest source texels (the lamps), then the brightest output texels
  // (where a wide lobe gathers several lamps), up to 8, two output texels apart at least.
  std::vector<Vec3> centres = brightest_directions(source, 6, std::max(lobe.angular_radius(), 4.0 * texel));
  for (const Vec3& d : brightest_directions(out, 8, 4.0 * texel)) {
    if (centres.size() >= 8) break;
    bool far = true;
    for (const Vec3& c : centres) far = far && c.dot(d) < std::cos(2.0 * texel);
    if (far) centres.push_back(d);
  }
  if (centres.empty()) return;
  const double reach = std::max(2.0 * lobe.angular_radius(), 2.0 * texel);
  const double omc = 1.0 - std::cos(std::min(kPi, reach));
  for (int i = 0; i < n; ++i) {
    const Vec3& c = centres[static_cast<std::size_t>(i) % centres.size()];
    set.add(sample_uniform_cone(c, omc, Vec2(rng.next_double(), rng.next_double())), ProbeSite::kSpot);
  }
}

// On and beside the great circles 90 degrees from the brightest source texels, where a
// lobe whose kernel has a kink at t = 0 (diffuse) bends most. A spot's map is about c k(t)
// there, so the candidates are ranked by the read-back error of a point's kernel on the
// output grid (readback_model.h PointMap, the lookup's own rule): on the circle it is
// sum_i w_i max(0, t_i) over the four texel centres around it, and it is also weighed a
// quarter and a half texel to either side and inside the polar caps, where the circle of a
// spot near the horizon crosses both poles (the candidates once skipped the caps, and the
// check stated 0.097% where a sun on the horizon of a 512-wide map erred by 0.145%).
void add_horizon(ProbeSet& set, const EnvMap& source, const EnvMap& out, const Lobe& lobe, int n, Pcg32& rng) {
  const std::vector<Vec3> centres = brightest_directions(source, 4, 0.25 * kPi);
  if (centres.empty() || n <= 0) return;
  const int w = out.width(), h = out.height();
  const double texel = kPi / h;
  // Half the probes go to the worst candidates overall, and half are spread: each circle is
  // cut into arcs, one probe per arc at its worst candidate. The ranking alone put every
  // probe where the point's error peaks (near a pole) and none where a disk's kink crossing
  // the equator erred most (stated 0.097%, real 0.145%); the arcs alone missed the peak.
  const int arcs = std::max(1, n / 2 / static_cast<int>(centres.size()));
  constexpr int kPerArc = 16;
  struct Candidate { double badness; Vec3 dir; };
  std::vector<Candidate> cands;
  for (const Vec3& c : centres) {
    PointMap point(lobe, out.convention(), w, h, c);
    const Frame f = make_frame(c);
    const double offset = rng.next_double();
    for (int a = 0; a < arcs; ++a) {
      double worst = -1;
      Vec3 best = c;
      for (int i = 0; i < kPerArc; ++i) {
        const double phi = kTwoPi * (a * kPerArc + i + offset) / (arcs * kPerArc);
        const Vec3 around = f.to_world(Vec3(std::cos(phi), std::sin(phi), 0.0));
        for (double across : {-0.5, -0.25, 0.0, 0.25, 0.5}) {
          const double t = across * texel;
          const Vec3 d = (around * std::sqrt(1.0 - t * t) + c * t).normalized();
          const double bad = point.error(d);
          cands.push_back({bad, d});
          if (bad > worst) {
            worst = bad;
            best = d;
          }
        }
      }
      set.add(best, ProbeSite::kHorizon);
    }
  }
  const std::size_t rest = static_cast<std::size_t>(std::max(0, n - arcs * static_cast<int>(centres.size())));
  const std::size_t keep = std::min(cands.size(), rest);
  std::partial_sort(cands.begin(), cands.begin() + static_cast<std::ptrdiff_t>(keep), cands.end(),
                    [](const Candidate& a, const Candidate& b) { return a.badness > b.badness; });
  for (std::size_t i = 0; i < keep; ++i) set.add(cands[i].dir, ProbeSite::kHorizon);
}

// The texels of largest |second difference| (luminance, along x with wrap and along y), each
// probed at the corner between it and its neighbours on the side of the larger neighbouring
// second difference, where the bilinear error of a bend is largest.
void add_curvature(ProbeSet& set, const EnvMap& out, int n) {
  const int w = out.width(), h = out.height();
  if (h < 3 || w < 3) return;
  std::vector<float> lum(out.texel_count());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) lum[static_cast<std::size_t>(y) * w + x] = static_cast<float>(luminance(out.at(x, y)));
  auto L = [&](int x, int y) { return lum[static_cast<std::size_t>(y) * w + ((x % w) + w) % w]; };
  auto dxx = [&](int x, int y) { return std::fabs(L(x - 1, y) + L(x + 1, y) - 2.0f * L(x, y)); };
  auto dyy = [&](int x, int y) {
    if (y <= 0 || y >= h - 1) return 0.0f;
    return std::fabs(L(x, y - 1) + L(x, y + 1) - 2.0f * L(x, y));
  };
  struct Cell { float score; int x, y; };
  std::vector<Cell> cells;
  cells.reserve(out.texel_count());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) cells.push_back({std::max(dxx(x, y), dyy(x, y)), x, y});
  const std::size_t keep = std::min<std::size_t>(cells.size(), static_cast<std::size_t>(n));
  std::partial_sort(cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(keep), cells.end(),
                    [](const Cell& a, const Cell& b) { return a.score > b.score; });
  for (std::size_t i = 0; i < keep; ++i) {
    const Cell& c = cells[i];
    if (!(c.score > 0.0f)) break;
    const double sx = dxx(c.x + 1, c.y) >= dxx(c.x - 1, c.y) ? 0.5 : -0.5;
    const double sy = c.y == 0 ? -0.5 : c.y == h - 1 ? 0.5 : dyy(c.x, c.y + 1) >= dyy(c.x, c.y - 1) ? 0.5 : -0.5;
    set.add(at_image(out, (c.x + 0.5 + sx) / w, (c.y + 0.5 + sy) / h), ProbeSite::kCurvature);
  }
}

// Between each pole and its row's centres (half an output texel), and within a texel of
// the seam at every latitude.
void add_poles_and_seam(ProbeSet& set, const EnvMap& out, int per_pole, int seam, Pcg32& rng) {
  const int w = out.width(), h = out.height();
  for (int i = 0; i < per_pole; ++i) {
    const double s = rng.next_double();
    const double t = 0.5 * rng.next_double() / h;
    set.add(at_image(out, s, t), ProbeSite::kPole);
    set.add(at_image(out, s + 0.5, 1.0 - t), ProbeSite::kPole);
  }
  for (int i = 0; i < seam; ++i) {
    // Stratified in t (equal steps of latitude), within half a texel of the seam (s = 0).
    const double t = (i + rng.next_double()) / seam;
    const double s = (rng.next_double() - 0.5) / w;
    set.add(at_image(out, s, t), ProbeSite::kSeam);
  }
}

}  // namespace

ProbeSet accuracy_probes(const EnvMap& source, const EnvMap& out, const Lobe& lobe, int count,
                         std::uint32_t seed) {
  ProbeSet set;
  if (count <= 0 || out.empty()) return set;
  Pcg32 rng(seed, 0x5bd1e995u);
  const int quarter = std::max(8, count / 4);
  const int eighth = std::max(8, count / 8);
  add_uniform(set, quarter, rng);
  // Lobes with a kink at their horizon (exponent below 2: the first derivative of t^n jumps
  // at t = 0) share the spots' quarter with the horizon.
  if (lobe.exponent < 2.0) {
    add_spots(set, source, out, lobe, quarter / 2, rng);
    add_horizon(set, source, out, lobe, quarter - quarter / 2, rng);
  } else {
    add_spots(set, source, out, lobe, quarter, rng);
  }
  add_curvature(set, out, quarter);
  add_poles_and_seam(set, out, eighth / 2, eighth, rng);
  return set;
}

}  // namespace ibl
