#include "ibl/prefilter.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "ibl/env_sampler.h"
#include "ibl/error.h"
#include "prefilter/check_reference.h"
#include "prefilter/exact.h"
#include "sphere/frame.h"
#include "prefilter/probe_set.h"
#include "prefilter/pyramid.h"
#include "prefilter/readback_model.h"
#include "sphere/rng.h"
#include "prefilter/sampled.h"
#include "sphere/sampling.h"
#include "prefilter/sh.h"
#include "prefilter/spots.h"
#include "prefilter/zonal.h"

namespace ibl {

const char* method_name(Method m) {
  switch (m) {
    case Method::kAuto: return "auto";
    case Method::kExact: return "exact";
    case Method::kPyramid: return "pyramid";
    case Method::kSh: return "sh";
    case Method::kSampled: return "sampled";
  }
  return "unknown";
}

Method parse_method(const std::string& name) {
  for (Method m : {Method::kAuto, Method::kExact, Method::kPyramid, Method::kSh, Method::kSampled}) {
    if (name == method_name(m)) return m;
  }
  throw Error(ErrorCode::kInvalidArgument,
              "unknown method '" + name + "' (expected auto, exact, pyramid, sh or sampled)");
}

std::vector<Lobe> default_chain() {
  std::vector<Lobe> chain{Lobe::diffuse()};
  for (double n : default_phong_exponents()) chain.push_back(Lobe::phong(n));
  chain.push_back(Lobe::mirror());
  return chain;
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Level of the spot-free pyramid whose texels are at most a sixth of the lobe's radius and
// that keeps at least 32 rows: coarser levels add error (measured on sunrise.exr, n = 64:
// 0.03% of the peak at a sixth, 0.2% at a third; on courtyard.exr the diffuse map erred by
// 1% from a 16 x 8 level, whose 11-degree texels blur the lobe's horizon). Lobes whose
// kernel bends sharply at its horizon (n < 2) take a twelfth: a sharp edge of the sky (the
// synthetic sky's horizon line) summed from 5.6-degree texels made the diffuse map err by
// 0.21% of the peak where a 2.8-degree level erred by 0.17% and the exact sum by 0.16%, and
// the check stated 0.14% (issue 18).
// `coarser` holds levels 1, 2, ... (coarser_levels); level 0 is the map itself.
int choose_level(const Lobe& lobe, const std::vector<EnvMap>& coarser) {
  const double radius = lobe.angular_radius();
  const double finest = lobe.exponent < 2.0 ? radius / 12.0 : radius / 6.0;
  int level = 0;
  while (level < static_cast<int>(coarser.size())) {
    const EnvMap& next = coarser[static_cast<std::size_t>(level)];
    if (next.height() < 32 || kPi / next.height() > finest) break;
    ++level;
  }
  return level;
}

double peak_luminance(const EnvMap& m) {
  double peak = 0;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) peak = std::max(peak, luminance(m.at(x, y)));
  return peak;
}

void set_row_means(const EnvMap& m, AccuracyReport& rep) {
  if (m.empty()) return;
  rep.has_row_means = true;
  rep.first_row_mean = m.row_mean(0);
  rep.last_row_mean = m.row_mean(m.height() - 1);
}

// The SH band limit for a lobe: the factors beyond it are below a quarter of the tolerance,
// so the truncated bands can move a value by at most that fraction of the residual's
// amplitude, itself below the peak.
int sh_bands_for(const Lobe& lobe, double tolerance) {
  return lobe.band_limit(std::clamp(0.25 * tolerance, 1e-6, 0.5), 2 * kShMaxBand);
}

// Bands beyond the source's row count hold nothing the texels can resolve (and the basis
// guard stops at kShMaxBand): the sh method caps there, and auto does not pick sh for
// lobes that would need more.
int sh_band_cap(const EnvMap& source) { return std::min(source.height(), kShMaxBand); }

// The bands after L that stand for all those the series leaves out, for the truncation's
// own estimate (run_one): the filter factors fall at least as l^-5/2 (diffuse) and the
// residual's bands do not grow, so the next L + 2 bands (at most 48) hold most of the tail.
int sh_tail_band(int bands, int cap) { return std::min(cap, bands + std::min(bands + 2, 48)); }

// Rough operation counts, to compare methods before running them (auto).
double pyramid_cost(const Lobe& lobe, const EnvMap& level, double fraction, int width) {
  const double omc = lobe.support_one_minus_cos(fraction);
  const double texel = (kTwoPi / level.width()) * (kPi / level.height());
  const double support = std::min(static_cast<double>(level.texel_count()) / 2.0, kTwoPi * omc / texel);
  return 0.5 * width * width * std::max(1.0, support);
}
double sh_cost(int bands, int width) {
  const double h = 0.5 * width;
  return h * (static_cast<double>(bands) * bands + static_cast<double>(width) * bands) * 3.0;
}

// One full-resolution map serves as the source and as its spot-free residual: the two differ
// only at the spot texels (at most one in 256), which as_source() and as_residual() rewrite
// when the state changes. At 16384 x 8192 each copy of the map is 1.5 GiB; the copies this
// replaces (the residual, and the pyramid's level 0) took the peak from 1.5 to 5.8 GB
// (issue 16).
struct Shared {
  Shared(EnvMap&& src, const PrefilterSettings& st) : map(std::move(src)), settings(st) {}
  EnvMap map;                                // read it through as_source / as_residual
  bool spot_free = false;                    // map holds the residual (split's kept values)
  const PrefilterSettings& settings;
  double fraction = 0;                       // support fraction of the source
  std::unique_ptr<SpotSplit> split;          // for pyramid and sh (its residual stays empty)
  std::vector<EnvMap> residual_coarser;      // levels 1, 2, ... of the spot-free pyramid
  std::vector<EnvMap> source_pyramid;        // for sampled
  std::unique_ptr<LuminanceTable> table;     // the check's, of the source
  std::map<int, std::unique_ptr<LuminanceTable>> level_tables;  // the check's, of coarser levels
  std::unique_ptr<EnvSampler> sampler;
  ShCoeffs coeffs;                           // of the spot-free map, for sh
  double projection_seconds = 0;
  int chain_bands = 0;                       // the largest band any lobe of the call needs
  int chain_lobes = 1;
  double work = 0;  // the estimated multiply-adds of the sums run so far (sum_work)
  std::unique_ptr<ReadbackModel> model;      // the error model's view of the source
  // Where the map run_one made last errs most by its method's own approximation (the sh
  // truncation's largest values), for verify() to probe; empty for the other methods.
  std::vector<Vec3> hints;
  double truncation = 0;  // and the largest |luminance| of that truncation (sh)
};

const EnvMap& as_source(Shared& s) {
  if (s.spot_free) {
    to_source(s.map, s.split->spots);
    s.spot_free = false;
  }
  return s.map;
}

void ensure_split(Shared& s) {
  if (s.split) return;
  const EnvMap& src = as_source(s);
  s.split = std::make_unique<SpotSplit>(
      find_spots(src, s.settings.max_spots >= 0 ? s.settings.max_spots : default_spot_cap(src), s.settings.spot_ratio));
  to_spot_free(s.map, s.split->spots);
  s.spot_free = true;
  s.residual_coarser = coarser_levels(s.map, 4);
}

const EnvMap& as_residual(Shared& s) {
  ensure_split(s);
  if (!s.spot_free) {
    to_spot_free(s.map, s.split->spots);
    s.spot_free = true;
  }
  return s.map;
}

// Level `level` of the spot-free pyramid (0: the map itself).
const EnvMap& residual_level(Shared& s, int level) {
  return level == 0 ? as_residual(s) : s.residual_coarser[static_cast<std::size_t>(level - 1)];
}

void ensure_projection(Shared& s, int bands, const ProgressFn& progress) {
  ensure_split(s);
  if (s.coeffs.max_band >= bands) return;
  const auto t0 = Clock::now();
  s.coeffs = sh_project(as_residual(s), bands, progress);
  s.projection_seconds = since(t0);
}

const ReadbackModel& ensure_model(Shared& s) {
  if (s.model) return *s.model;
  const EnvMap& residual = as_residual(s);  // makes s.split: before *s.split is read
  s.model = std::make_unique<ReadbackModel>(make_readback_model(residual, *s.split, s.settings.reader));
  return *s.model;
}

// The smallest power-of-two width (at least 16) whose predicted read-back error
// (readback_model.h) is within 80% of the tolerance, at most max_width.
int choose_width(Shared& shared, const Lobe& lobe, double tolerance, int max_width) {
  const ReadbackModel& model = ensure_model(shared);
  int w = 16;
  while (w < max_width && predicted_readback_error(model, lobe, w, -1.0) > 0.8 * tolerance) w *= 2;
  return std::min(w, max_width);
}

// The level of the spot-free pyramid the pyramid method sums for `lobe`.
int pyramid_level(Shared& shared, const Lobe& lobe) {
  ensure_split(shared);
  const int levels = 1 + static_cast<int>(shared.residual_coarser.size());
  return shared.settings.source_level >= 0 ? std::min(shared.settings.source_level, levels - 1)
                                           : choose_level(lobe, shared.residual_coarser);
}

// The estimated multiply-adds of the texel sum `method` makes for `lobe` at `width`
// (exact_work_estimate), or of the lookups the sampled method makes (output texels x
// samples); 0 for sh (bounded by its band cap) and the mirror.
double sum_work(Shared& shared, const Lobe& lobe, Method method, int width) {
  if (lobe.kind == Lobe::Kind::kMirror) return 0.0;
  const int height = std::max(1, width / 2);
  // The estimate's support comes from the source's peak: read in the source state (the
  // spot-free map's lower peak gave a narrower cone and an estimate 30% low).
  if (method == Method::kExact) return exact_work_estimate(as_source(shared), lobe, width, height, shared.settings.neglect);
  if (method == Method::kPyramid) {
    const EnvMap& level = residual_level(shared, pyramid_level(shared, lobe));
    return exact_work_estimate(level, lobe, width, height, shared.settings.neglect);
  }
  if (method == Method::kSampled) {
    return static_cast<double>(width) * static_cast<double>(height) * static_cast<double>(shared.settings.samples);
  }
  return 0.0;
}

// The sh map's own error, estimated on this input: bands L+1..tail_band of the spot-free
// map's series under the lobe's factors (and what the window took from bands <= L), the part
// the map leaves out, rendered on a grid fine enough for its hills (four texels per
// wavelength of the highest band). Returns its largest |luminance| and sets shared.hints to
// the directions of its 16 largest values, a quarter wavelength apart at least.
double sh_truncation(Shared& shared, const Lobe& lobe, const ShFilter& kept, int bands, int tail_band, int width) {
  shared.hints.clear();
  if (tail_band <= bands || shared.coeffs.max_band < tail_band) return 0.0;
  const int top = shared.coeffs.max_band;
  const std::vector<double> full = lobe.band_factors(top);
  const std::vector<double> held = sh_filter_factors(kept, top);
  ShFilter tail;
  tail.band_factors.assign(static_cast<std::size_t>(top) + 1, 0.0);
  for (int l = 0; l <= tail_band; ++l) {
    tail.band_factors[static_cast<std::size_t>(l)] = full[static_cast<std::size_t>(l)] - held[static_cast<std::size_t>(l)];
  }
  int w = 32;
  while (w < width && w < 4 * (tail_band + 1)) w *= 2;
  const EnvMap t = sh_render(shared.coeffs, w, w / 2, tail, shared.map.convention());
  struct At { double value; int x, y; };
  std::vector<At> all;
  all.reserve(static_cast<std::size_t>(t.texel_count()));
  for (int y = 0; y < t.height(); ++y) {
    for (int x = 0; x < t.width(); ++x) all.push_back({std::fabs(luminance(t.at(x, y))), x, y});
  }
  std::sort(all.begin(), all.end(), [](const At& a, const At& b) { return a.value > b.value; });
  const double apart = std::cos(0.25 * kTwoPi / (tail_band + 1));
  for (const At& a : all) {
    if (shared.hints.size() >= 16) break;
    const Vec3 d = t.texel_direction(a.x, a.y);
    bool far = true;
    for (const Vec3& h : shared.hints) far = far && h.dot(d) < apart;
    if (far) shared.hints.push_back(d);
  }
  return all.empty() ? 0.0 : all.front().value;
}

PrefilteredMap run_one(Shared& shared, const Lobe& lobe, Method method, int width,
                       const ProgressFn& progress) {
  const PrefilterSettings& st = shared.settings;
  shared.hints.clear();
  shared.truncation = 0;
  // Its size and convention; the texels are read through as_source / as_residual.
  const EnvMap& src = shared.map;
  // Bounded before it starts (issue 17): an exact sum's work grows with the output's texels
  // times the source's texels under the lobe. The limit holds for the whole call, so a chain
  // of lobes (and auto's refinements) cannot add up to more either.
  const double work = sum_work(shared, lobe, method, width);
  if (shared.work + work > st.max_work) {
    char buf[360];
    std::snprintf(buf, sizeof buf,
                  "prefilter: %s at %dx%d by the %s sum needs about %.3g multiply-adds (%.3g with "
                  "the maps before it), over the limit of %.3g (choose a smaller width or another "
                  "method, or raise the limit with --max-work)",
                  lobe.name().c_str(), width, std::max(1, width / 2), method_name(method), work,
                  shared.work + work, st.max_work);
    throw Error(ErrorCode::kTooLarge, buf);
  }
  shared.work += work;
  PrefilteredMap result;
  result.lobe = lobe;
  AccuracyReport& rep = result.report;
  rep.method = method;
  rep.width = width;
  rep.height = std::max(1, width / 2);
  rep.reader = st.reader;
  const auto t0 = Clock::now();
  double sampled_std_error = 0;
  // The bright spots are added after the method's own progress reached 1: asked again at 1,
  // the callback can still cancel them.
  const std::function<bool()> still = [&]() { return !progress || progress(1.0); };

  if (lobe.kind == Lobe::Kind::kMirror) {
    // The mirror is the map itself: no convolution, no error of its own.
    result.map = as_source(shared);
    rep.method = Method::kExact;
    rep.width = src.width();
    rep.height = src.height();
    rep.source_width = src.width();
    rep.detail = "the source map itself";
    rep.reader = Reader::kBilinear;  // read as the world itself is
    // The peak the report promises for every map (found by fuzzing the C ABI: it was 0).
    rep.peak = peak_luminance(result.map);
    rep.seconds = since(t0);
    set_row_means(result.map, rep);
    return result;
  }

  switch (method) {
    case Method::kExact:
      result.map = convolve_exact(as_source(shared), lobe, rep.width, rep.height, progress, st.neglect);
      rep.source_width = src.width();
      rep.detail = "texel sum over the full-resolution map";
      break;
    case Method::kPyramid: {
      const int level = pyramid_level(shared, lobe);
      const EnvMap& level_map = residual_level(shared, level);
      result.map = convolve_exact(level_map, lobe, rep.width, rep.height, progress, st.neglect);
      add_spots(result.map, shared.split->spots, src.width(), src.height(), lobe, shared.fraction,
                still);
      rep.source_width = level_map.width();
      rep.spots = static_cast<int>(shared.split->spots.size());
      char buf[160];
      std::snprintf(buf, sizeof buf, "texel sum over level %d (%dx%d) of the spot-free map + %d spots at full resolution",
                    level, level_map.width(), level_map.height(), rep.spots);
      rep.detail = buf;
      break;
    }
    case Method::kSampled: {
      if (!shared.sampler) {
        shared.source_pyramid = build_pyramid(as_source(shared), 1);
        shared.sampler = std::make_unique<EnvSampler>(as_source(shared));
      }
      SampledSettings ss;
      ss.samples = st.samples;
      ss.filtered_importance = st.filtered_importance;
      ss.seed = st.seed;
      result.map = convolve_sampled(shared.source_pyramid, *shared.sampler, lobe, rep.width,
                                    rep.height, ss, progress, &sampled_std_error);
      rep.samples = st.samples;
      rep.source_width = src.width();
      rep.detail = std::to_string(st.samples) + " samples per texel, MIS of lobe and map sampling" +
                   (st.filtered_importance
                        ? ", filtered importance sampling (its blur bias is not in the expected error)"
                        : "");
      break;
    }
    case Method::kSh: {
      const int needed = st.sh_bands > 0 ? st.sh_bands : sh_bands_for(lobe, st.tolerance);
      const int bands = std::min(needed, sh_band_cap(src));
      const int tail_band = sh_tail_band(bands, sh_band_cap(src));
      // The projection is shared by the chain: charge it to the first map that needs it.
      const bool fresh = shared.coeffs.max_band < tail_band;
      ensure_projection(shared, std::max(tail_band, shared.chain_bands), {});
      ShFilter filter;
      filter.band_factors = lobe.band_factors(shared.coeffs.max_band);
      for (std::size_t l = static_cast<std::size_t>(bands) + 1; l < filter.band_factors.size(); ++l) {
        filter.band_factors[l] = 0.0;
      }
      if (st.sh_window < 0 || st.sh_window > 2) {
        throw Error(ErrorCode::kInvalidArgument, "prefilter: sh_window must be 0, 1 or 2");
      }
      filter.window = static_cast<ShWindow>(st.sh_window);
      filter.window_width = bands + 1.0;
      result.map = sh_render(shared.coeffs, rep.width, rep.height, filter, src.convention(), progress);
      const double truncation = sh_truncation(shared, lobe, filter, bands, tail_band, rep.width);
      add_spots(result.map, shared.split->spots, src.width(), src.height(), lobe, shared.fraction,
                still);
      rep.sh_bands = bands;
      rep.spots = static_cast<int>(shared.split->spots.size());
      rep.source_width = src.width();
      rep.detail = "SH to band " + std::to_string(bands) + " of the spot-free map + " +
                   std::to_string(rep.spots) + " spots at full resolution" +
                   (fresh ? "" : " (projection shared with an earlier lobe)") +
                   (bands < needed ? " (capped from band " + std::to_string(needed) + " at the source's rows)" : "");
      shared.truncation = truncation;
      break;
    }
    case Method::kAuto:
      throw Error(ErrorCode::kInternal, "auto must be resolved before running");
  }
  rep.seconds = since(t0);
  rep.peak = peak_luminance(result.map);
  set_row_means(result.map, rep);
  rep.expected_error = predicted_readback_error(ensure_model(shared), lobe, rep.width, rep.peak);
  // sh adds its truncation, estimated on this input (sh_truncation).
  if (method == Method::kSh && rep.peak > 0) {
    rep.expected_error += shared.truncation / rep.peak;
    char buf[120];
    std::snprintf(buf, sizeof buf, "; bands %d-%d left out: up to %.3g%% of the peak", rep.sh_bands + 1,
                  sh_tail_band(rep.sh_bands, sh_band_cap(src)), 100.0 * shared.truncation / rep.peak);
    rep.detail += buf;
  }
  // Monte Carlo adds its noise: the largest of thousands of texel errors reaches about three
  // to four standard errors; the percentile estimate of sampled.h already leans high.
  if (method == Method::kSampled && rep.peak > 0) rep.expected_error += 3.0 * sampled_std_error / rep.peak;
  return result;
}

// The pattern search of verify(): appends every direction it evaluates (with its start's
// site) to dirs/sites/err/ref.
void refine_worst(const std::function<double(const Vec3&)>& reference, const PrefilteredMap& pm,
                  const MapReader& read, std::vector<Vec3>& dirs,
                  std::vector<ProbeSite>& sites, std::vector<double>& err, std::vector<double>& ref,
                  const ProgressFn& progress) {
  constexpr int kStarts = 8, kRounds = 6;
  const double texel = kPi / std::max(1, pm.map.height());
  std::vector<std::size_t> order(err.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return err[a] > err[b]; });
  struct Climber { Vec3 dir; double err; ProbeSite site; double step; };
  std::vector<Climber> climbers;
  for (std::size_t i : order) {
    if (static_cast<int>(climbers.size()) >= kStarts || !(err[i] > 0)) break;
    bool far = true;
    for (const Climber& c : climbers) far = far && c.dir.dot(dirs[i]) < std::cos(2.0 * texel);
    if (far) climbers.push_back({dirs[i], err[i], sites[i], 0.5 * texel});
  }
  for (int round = 0; round < kRounds && !climbers.empty(); ++round) {
    std::vector<Vec3> next(4 * climbers.size());
    for (std::size_t c = 0; c < climbers.size(); ++c) {
      const Frame f = make_frame(climbers[c].dir);
      const double h = climbers[c].step;
      const Vec3 offsets[4] = {f.t * h, f.t * -h, f.b * h, f.b * -h};
      for (int k = 0; k < 4; ++k) next[4 * c + static_cast<std::size_t>(k)] = (climbers[c].dir + offsets[k]).normalized();
    }
    std::vector<double> e(next.size()), r(next.size());
    tbb::parallel_for(std::size_t(0), next.size(), [&](std::size_t i) {
      r[i] = reference(next[i]);
      e[i] = std::fabs(luminance(read.lookup(next[i])) - r[i]);
    });
    for (std::size_t c = 0; c < climbers.size(); ++c) {
      std::size_t best = next.size();
      for (std::size_t k = 4 * c; k < 4 * c + 4; ++k) {
        dirs.push_back(next[k]);
        sites.push_back(climbers[c].site);
        err.push_back(e[k]);
        ref.push_back(r[k]);
        if (e[k] > climbers[c].err && (best == next.size() || e[k] > e[best])) best = k;
      }
      if (best < next.size()) {
        climbers[c].dir = next[best];
        climbers[c].err = e[best];
      } else {
        climbers[c].step *= 0.5;
      }
    }
    if (progress && !progress(1.0)) throw Error(ErrorCode::kCancelled, "cancelled by the progress callback");
  }
}

// progress(f), f in [0, 1] over the probes, is called from this thread between chunks of
// probes (never from TBB's workers), so a cancel lands within one chunk's time.
void verify(Shared& shared, PrefilteredMap& pm, const ProgressFn& progress) {
  const PrefilterSettings& st = shared.settings;
  AccuracyReport& rep = pm.report;
  if (pm.lobe.kind == Lobe::Kind::kMirror || st.probes <= 0) return;
  const auto t0 = Clock::now();
  ensure_split(shared);  // first: it leaves the map spot-free
  const EnvMap& source = as_source(shared);
  ProbeSet probes = accuracy_probes(source, pm.map, pm.lobe, st.probes, st.seed);
  for (const Vec3& d : shared.hints) probes.add(d, ProbeSite::kTruncation);
  const std::vector<Vec3>& dirs = probes.dirs;
  // The map as its reader reads it (for cubic, the coefficients solved once here).
  const MapReader read(pm.map, rep.reader);
  std::vector<double> err(dirs.size());
  std::vector<double> ref_lum(dirs.size());
  // One table for every lobe's check (its luminances and trigonometry), of the source state.
  // Over check_full_texels the full sums are few (narrow lobes' small supports and eight
  // probes per lobe): a source over 2^22 texels (16 MiB of luminance) is read from its RGB
  // rather than copied (the copy is 0.5 GiB at 16k; reading RGB cost 10% more at 1k).
  if (!shared.table) {
    const bool store = static_cast<double>(source.width()) * source.height() <= st.check_full_texels ||
                       source.texel_count() <= (std::size_t(1) << 22);
    shared.table = std::make_unique<LuminanceTable>(source, st.neglect, shared.fraction, store);
  }
  const LuminanceTable& table = *shared.table;
  const std::function<double(const Vec3&)> full = [&](const Vec3& d) {
    return convolve_exact_luminance_at(table, pm.lobe, d);
  };
  // On a large source, wide lobes are checked against a coarser level plus the spots
  // (check_reference.h); what that leaves out is measured below and added.
  const int level = check_reference_level(pm.lobe, source.width(), source.height(),
                                          1 + static_cast<int>(shared.residual_coarser.size()), st.check_full_texels);
  std::unique_ptr<CheckReference> reduced;
  if (level > 0) {
    std::unique_ptr<LuminanceTable>& lt = shared.level_tables[level];
    if (!lt) lt = std::make_unique<LuminanceTable>(shared.residual_coarser[static_cast<std::size_t>(level - 1)], st.neglect, shared.fraction);
    reduced = std::make_unique<CheckReference>(*lt, shared.split->spots, source.width(), source.height(), pm.lobe);
  }
  const std::function<double(const Vec3&)> reference =
      reduced ? std::function<double(const Vec3&)>([&](const Vec3& d) { return reduced->at(d); }) : full;
  constexpr std::size_t kChunk = 32;
  for (std::size_t start = 0; start < dirs.size(); start += kChunk) {
    const std::size_t end = std::min(dirs.size(), start + kChunk);
    tbb::parallel_for(start, end, [&](std::size_t i) {
      ref_lum[i] = reference(dirs[i]);
      err[i] = std::fabs(luminance(read.lookup(dirs[i])) - ref_lum[i]);
    });
    if (progress && !progress(static_cast<double>(end) / static_cast<double>(dirs.size()))) {
      throw Error(ErrorCode::kCancelled, "cancelled by the progress callback");
    }
  }
  double sum = 0;
  for (double e : err) sum += e;
  const std::size_t placed = dirs.size();
  // Then climb: the largest errors sit on ridges (a kink's circle) and in broad hills (a
  // truncated SH series' ringing) that a few hundred probes cross near, not at. So the eight
  // worst probes, two output texels apart at least, each move to the largest of their four
  // neighbours at a step of half an output texel, halving it when none is larger, down to a
  // sixteenth (a pattern search, at most 4 x 8 x 6 = 192 more exact sums). On forest.exr's
  // diffuse map the placed probes found 0.042% where dense probes found 0.068%.
  std::vector<Vec3> all = dirs;
  std::vector<ProbeSite> sites = probes.sites;
  refine_worst(reference, pm, read, all, sites, err, ref_lum, progress);
  // The coarser reference's own error: the full sum at the four worst probes and the four
  // brightest references (where a spot's merged points or a block's mean would show), its
  // largest difference added to every probe's error, and the exact error kept where known.
  double reference_error = 0;
  std::vector<std::size_t> exact_at;
  if (reduced) {
    std::vector<std::size_t> by_err(err.size()), by_ref(err.size());
    for (std::size_t i = 0; i < err.size(); ++i) by_err[i] = by_ref[i] = i;
    std::sort(by_err.begin(), by_err.end(), [&](std::size_t a, std::size_t b) { return err[a] > err[b]; });
    std::sort(by_ref.begin(), by_ref.end(), [&](std::size_t a, std::size_t b) { return ref_lum[a] > ref_lum[b]; });
    for (const auto* list : {&by_err, &by_ref}) {
      for (std::size_t k = 0, taken = 0; k < list->size() && taken < 4; ++k) {
        const std::size_t i = (*list)[k];
        if (std::find(exact_at.begin(), exact_at.end(), i) != exact_at.end()) continue;
        exact_at.push_back(i);
        ++taken;
      }
    }
    std::vector<double> exact(exact_at.size());
    tbb::parallel_for(std::size_t(0), exact_at.size(), [&](std::size_t k) { exact[k] = full(all[exact_at[k]]); });
    for (std::size_t k = 0; k < exact_at.size(); ++k) {
      const std::size_t i = exact_at[k];
      reference_error = std::max(reference_error, std::fabs(exact[k] - ref_lum[i]));
      ref_lum[i] = exact[k];
      err[i] = std::fabs(luminance(read.lookup(all[i])) - exact[k]);
    }
  }
  // The peak of the exact filtered map: the larger of the output's and the probes' peaks.
  double peak = rep.peak;
  for (double l : ref_lum) peak = std::max(peak, l);
  double worst = 0;
  std::size_t worst_at = 0;
  for (std::size_t i = 0; i < err.size(); ++i) {
    if (err[i] > worst) {
      worst = err[i];
      worst_at = i;
    }
  }
  worst += reference_error;
  if (reduced) {
    const EnvMap& lm = shared.residual_coarser[static_cast<std::size_t>(level - 1)];
    char buf[260];
    std::snprintf(buf, sizeof buf,
                  "; checked against level %d (%dx%d) of the spot-free map + %d spot points, which differed "
                  "from the full %dx%d sum by at most %.3g%% of the peak at %d probes (added to the error)",
                  level, lm.width(), lm.height(), reduced->point_count(), source.width(), source.height(),
                  peak > 0 ? 100.0 * reference_error / peak : 0.0, static_cast<int>(exact_at.size()));
    rep.detail += buf;
  }
  rep.worst_site = all.empty() ? "" : std::string(probe_site_name(sites[worst_at])) + (worst_at >= placed ? ", refined" : "");
  rep.worst_direction = all.empty() ? Vec3(0, 0, 0) : all[worst_at];
  rep.peak = peak;
  rep.probes = static_cast<int>(all.size());
  // The mean is over the placed probes only: the climbed ones are not a sample of the sphere.
  rep.measured_mean = peak > 0 ? (sum / static_cast<double>(placed) + reference_error) / peak : 0.0;
  rep.measured_max = peak > 0 ? worst / peak : 0.0;
  rep.verified = true;
  rep.verify_seconds = since(t0);
}

// Auto: both spot-splitting methods keep the bright spots exact, and their own errors
// (a coarser level for pyramid, truncated bands for sh) are set well below the tolerance;
// the read-back error of the output size dominates and is the same for both. So the
// cheaper one by operation count wins.
Method choose_method(Shared& shared, const Lobe& lobe, int width, std::string* reason) {
  if (lobe.kind == Lobe::Kind::kMirror) {
    *reason = "the mirror is the map itself";
    return Method::kExact;
  }
  ensure_split(shared);
  const EnvMap& level = residual_level(shared, choose_level(lobe, shared.residual_coarser));
  const int bands = sh_bands_for(lobe, shared.settings.tolerance);
  const double cp = pyramid_cost(lobe, level, shared.fraction, width);
  if (bands > sh_band_cap(shared.map)) {
    *reason = "width " + std::to_string(width) + " from the tolerance; pyramid, as sh would need band " +
              std::to_string(bands) + ", beyond what the source's rows resolve";
    return Method::kPyramid;
  }
  // Projection is paid once per chain; count it only if not yet done.
  // The projection is paid once per call, at the chain's largest band: each lobe carries
  // its share (nothing once it is done).
  const int pb = std::max(bands, shared.chain_bands);
  const double projection = shared.coeffs.max_band >= bands
                                ? 0.0
                                : static_cast<double>(shared.map.height()) *
                                      (static_cast<double>(shared.map.width()) * pb + 4.0 * pb * pb) * 3.0 /
                                      shared.chain_lobes;
  const double cs = sh_cost(bands, width) + projection;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "width %d from the tolerance; pyramid (level %dx%d) ~%.3g ops vs sh (band %d) ~%.3g ops",
                width, level.width(), level.height(), cp, bands, cs);
  *reason = buf;
  return cp <= cs ? Method::kPyramid : Method::kSh;
}

}  // namespace

std::vector<PrefilteredMap> prefilter(EnvMap source, const std::vector<Lobe>& lobes,
                                      const PrefilterSettings& settings, const ProgressFn& progress) {
  if (source.empty()) throw Error(ErrorCode::kInvalidArgument, "prefilter: empty source map");
  if (!(settings.tolerance > 0.0) || settings.tolerance > 1.0) {
    throw Error(ErrorCode::kInvalidArgument, "prefilter: tolerance must be in (0, 1]");
  }
  if (settings.width < 0 || settings.width > 65536 || settings.max_width < 16 || settings.max_width > 65536) {
    throw Error(ErrorCode::kInvalidArgument, "prefilter: width must be 0 (auto) or in 1..65536");
  }
  if (settings.width > 0 &&
      std::int64_t{settings.width} * (settings.width / 2) > settings.max_pixels) {
    throw Error(ErrorCode::kTooLarge,
                "prefilter: width " + std::to_string(settings.width) + " makes " +
                    std::to_string(settings.width) + "x" + std::to_string(settings.width / 2) +
                    " maps, over the limit of " + std::to_string(settings.max_pixels) +
                    " pixels (raise it with --max-pixels)");
  }
  if (settings.reader == Reader::kCubic && settings.width > 0 && (settings.width % 2 != 0 || settings.width < 4)) {
    throw Error(ErrorCode::kInvalidArgument,
                "prefilter: the cubic reader needs an even width of at least 4 (its spline runs round each "
                "meridian circle, column x and x + width/2), got " + std::to_string(settings.width));
  }
  if (settings.reader != Reader::kBilinear && settings.reader != Reader::kCubic) {
    throw Error(ErrorCode::kInvalidArgument, "prefilter: unknown reader");
  }
  if (settings.max_spots < -1) {
    throw Error(ErrorCode::kInvalidArgument, "prefilter: max_spots must be -1 (auto) or >= 0");
  }
  if (settings.samples < 2 && settings.method == Method::kSampled) {
    throw Error(ErrorCode::kInvalidArgument, "prefilter: sampled needs at least 2 samples");
  }
  const int source_width = source.width(), source_height = source.height();
  const int band_cap = sh_band_cap(source);
  Shared shared(std::move(source), settings);
  shared.fraction = support_fraction(shared.map, settings.neglect);
  shared.chain_lobes = 0;
  for (const Lobe& l : lobes) {
    if (l.kind == Lobe::Kind::kMirror) continue;
    ++shared.chain_lobes;
    const int need = settings.sh_bands > 0 ? settings.sh_bands : sh_bands_for(l, settings.tolerance);
    if (settings.method == Method::kAuto && need > band_cap) continue;  // auto: pyramid
    shared.chain_bands = std::max(shared.chain_bands, sh_tail_band(std::min(need, band_cap), band_cap));
  }
  shared.chain_lobes = std::max(1, shared.chain_lobes);
  // Auto's first choice is never more than twice as wide as its source (finer texels add
  // little the source does not hold); only a measured error beyond the tolerance goes on.
  // No automatic width makes a map over the pixel budget either (width x width/2 texels).
  const int budget_width = static_cast<int>(std::min<double>(
      65536.0, std::floor(std::sqrt(2.0 * static_cast<double>(std::max<std::int64_t>(settings.max_pixels, 512))))));
  // The cubic reader pairs column x with x + W/2: its widths are even (4 at least).
  const int max_width = settings.reader == Reader::kCubic ? std::max(4, std::min(settings.max_width, budget_width) & ~1)
                                                          : std::min(settings.max_width, budget_width);
  // A source's resolution is that of its coarser axis: a 2:1 map as fine as its rows is
  // 2 x height wide (a 4097 x 1 strip, loaded with any_aspect, holds no more than a 2 x 1 map
  // and made 8194-wide outputs).
  const int source_span = static_cast<int>(std::min<std::int64_t>(source_width, 2 * std::int64_t{source_height}));
  const int auto_max_width = std::min(max_width, std::max(64, 2 * source_span));

  std::vector<PrefilteredMap> out;
  const double total = static_cast<double>(lobes.size());
  for (std::size_t i = 0; i < lobes.size(); ++i) {
    const Lobe& lobe = lobes[i];
    // Progress of this lobe mapped into its share of the whole call.
    const ProgressFn sub = [&](double f) {
      return !progress || progress((static_cast<double>(i) + f * (settings.verify ? 0.7 : 1.0)) / total);
    };
    int width = settings.width > 0 ? settings.width
                                   : choose_width(shared, lobe, settings.tolerance, auto_max_width);
    Method method = settings.method;
    std::string reason;
    if (method == Method::kAuto) {
      method = choose_method(shared, lobe, width, &reason);
    }
    // A lobe narrower than a few source texels is smooth on its own scale, and its read-back
    // error falls with the output's texels whatever the source holds (issue 18). Where the
    // model predicts more than the tolerance at twice the source's width, auto goes on by the
    // model, as the check's refinement below would by measurement, within the work limit:
    // n = 4096 on sunrise.exr predicted 0.95% at 2048 wide (measured 0.87%) and 0.24% at 4096
    // (measured 0.22%); without the check the map stayed at 2048, over the tolerance, and with
    // it the 2048 map was made, checked and thrown away.
    if (settings.method == Method::kAuto && settings.width == 0 && width == auto_max_width &&
        auto_max_width < max_width && lobe.kind != Lobe::Kind::kMirror) {
      const double at_cap = predicted_readback_error(ensure_model(shared), lobe, width, -1.0);
      if (at_cap > settings.tolerance) {
        const int wider = choose_width(shared, lobe, settings.tolerance, max_width);
        std::string wider_reason;
        const Method wider_method = choose_method(shared, lobe, wider, &wider_reason);
        const double wider_work = sum_work(shared, lobe, wider_method, wider);
        char buf[240];
        if (shared.work + wider_work <= settings.max_work) {
          std::snprintf(buf, sizeof buf, "; past twice the source's width, as the model predicts %.3g at %d", at_cap, width);
          width = wider;
          method = wider_method;
          reason = wider_reason + buf;
        } else {
          std::snprintf(buf, sizeof buf, "; width %d not tried: its sum needs about %.3g multiply-adds, over what is left of the limit of %.3g",
                        wider, wider_work, settings.max_work);
          reason += buf;
        }
      }
    }
    // the check's share of this lobe: the last 30%
    const ProgressFn check = [&](double f) {
      return !progress || progress((static_cast<double>(i) + 0.7 + 0.3 * f) / total);
    };
    PrefilteredMap pm = run_one(shared, lobe, method, width, sub);
    pm.report.reason = reason;
    // Without the check, the model stands for it: the width was chosen from the model at an
    // estimated peak, and at the map's own peak it can predict more than the tolerance
    // (studio.exr for the cubic reader: phong_2 0.69% at 64 wide, phong_645 0.52% at 256).
    // Auto then doubles by the model as it would by measurement, within the work limit,
    // while the read-back is most of the predicted error (a wider map cuts only that, not a
    // method's own truncation) and keeps the finer map only if it predicts less.
    while (!settings.verify && settings.method == Method::kAuto && settings.width == 0 &&
           lobe.kind != Lobe::Kind::kMirror && pm.report.expected_error > settings.tolerance &&
           pm.report.width * 2 <= max_width &&
           predicted_readback_error(ensure_model(shared), lobe, pm.report.width, pm.report.peak) >=
               0.5 * pm.report.expected_error &&
           shared.work + sum_work(shared, lobe, method, pm.report.width * 2) <= settings.max_work) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "; width doubled as the model predicted %.3g at width %d", pm.report.expected_error,
                    pm.report.width);
      PrefilteredMap finer = run_one(shared, lobe, method, pm.report.width * 2, sub);
      if (!(finer.report.expected_error < pm.report.expected_error)) break;
      reason += buf;
      pm = std::move(finer);
      pm.report.reason = reason;
    }
    if (settings.verify) {
      verify(shared, pm, check);
      // Auto refines what the check shows is not enough: double the width while it helps,
      // and keep the finer map only if it measured lower (else the coarser one stays).
      // The first choice stays within twice the source's width, but where the check measures
      // more than the tolerance the doubling goes on up to max_width: a lobe narrower than a
      // few source texels (n = 2048 on a 512-wide map, a sun 1 degree from the pole) is a
      // smooth function on its own scale, and the read-back error falls with the output's
      // texels whatever the source holds (issue 18: 1.9% at 1024 wide).
      while (settings.method == Method::kAuto && settings.width == 0 && pm.report.measured_max > settings.tolerance &&
             pm.report.width * 2 <= max_width && lobe.kind != Lobe::Kind::kMirror) {
        const double before = pm.report.measured_max;
        const double finer_work = sum_work(shared, lobe, method, pm.report.width * 2);
        if (shared.work + finer_work > settings.max_work) {
          char buf[220];
          std::snprintf(buf, sizeof buf, "; width %d not tried: its sum needs about %.3g multiply-adds, over what is left of the limit of %.3g",
                        pm.report.width * 2, finer_work, settings.max_work);
          pm.report.reason += buf;
          break;
        }
        PrefilteredMap finer = run_one(shared, lobe, method, pm.report.width * 2, sub);
        finer.report.reason = reason + "; width doubled after measuring " + std::to_string(before);
        verify(shared, finer, check);
        if (!(finer.report.measured_max < before)) {
          pm.report.reason += "; width " + std::to_string(finer.report.width) + " measured " +
                              std::to_string(finer.report.measured_max) + ", no better: kept width " +
                              std::to_string(pm.report.width);
          break;
        }
        reason = finer.report.reason;
        pm = std::move(finer);
      }
    }
    // Say so when the tolerance is not met (issue 18): the map is the best auto could make
    // within its limits, and the report keeps the reason it stopped.
    AccuracyReport& rep = pm.report;
    const double stated = rep.verified ? rep.measured_max : rep.expected_error;
    if (lobe.kind != Lobe::Kind::kMirror && stated > settings.tolerance) {
      rep.tolerance_met = false;
      char buf[200];
      std::snprintf(buf, sizeof buf, "; the tolerance %.3g is not met: %s error %.3g at width %d%s",
                    settings.tolerance, rep.verified ? "measured" : "expected", stated, rep.width,
                    settings.method != Method::kAuto || settings.width > 0
                        ? " (the method or width was set, so auto did not refine)"
                        : (rep.width * 2 > max_width ? " (max_width reached)" : ""));
      rep.reason += buf;
    }
    if (progress && !progress((static_cast<double>(i) + 1.0) / total)) {
      throw Error(ErrorCode::kCancelled, "cancelled by the progress callback");
    }
    out.push_back(std::move(pm));
  }
  return out;
}

}  // namespace ibl
