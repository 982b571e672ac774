// The prefilter: an environment map in, the maps that light a scene out (DESIGN.md section 3
// fixes the units): the diffuse map E/pi, Phong maps for any exponent, the mirror, each with
// an honest accuracy report.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ibl/limits.h"
#include "ibl/envmap.h"
#include "ibl/lobe.h"
#include "ibl/map_reader.h"
#include "ibl/progress.h"

namespace ibl {

enum class Method : int {
  kAuto = 0,     // the cheapest method and output size that meet the tolerance (the default)
  kExact = 1,    // the texel sum over the full-resolution map: the reference
  kPyramid = 2,  // the exact sum over a coarser level of the map with its bright spots split
                 // off, plus the spots summed exactly at full resolution
  kSh = 3,       // spherical harmonics of the spot-free map, convolved by Funk-Hecke, plus spots
  kSampled = 4,  // Monte Carlo: lobe and map importance sampling combined by MIS
};
const char* method_name(Method m);
Method parse_method(const std::string& name);  // throws Error(kInvalidArgument)

struct PrefilterSettings {
  Method method = Method::kAuto;
  // Target of the largest error, read back by `reader`, relative to the peak of the
  // filtered map. Sets output sizes (and, for auto, the method's own parameters).
  double tolerance = 0.005;
  // How the maps will be read (map_reader.h): the check measures through it, the error
  // model predicts for it and auto's widths follow it. Cubic needs an even width; the
  // mirror, the source itself, is always bilinear.
  Reader reader = Reader::kBilinear;
  int width = 0;             // output width (height = width / 2); 0 = chosen from tolerance
  int max_width = 4096;      // never larger than this when chosen automatically
  std::int64_t max_pixels = kDefaultMaxPixels;  // refuse a larger output map (limits.h)
  // Refuse (kTooLarge) an exact or pyramid sum estimated above this many multiply-adds
  // (limits.h); auto's width doubling stops below it instead.
  double max_work = kDefaultMaxPrefilterWork;
  int source_level = -1;     // pyramid: level of the spot-free map to sum (-1 = from the lobe)
  // Bright texels split off and summed exactly (pyramid, sh). -1: one in 256 of the source's
  // texels (2048 on a 1024x512 map), a fixed share of the sphere, so the same lamps are split
  // off at every resolution (a fixed count split off a quarter of them at 2048x1024, and the
  // rest, blurred by a coarse level, erred by 1% of the peak on studio.exr).
  int max_spots = -1;
  double spot_ratio = 16.0;  // a spot is this many times brighter than the mean luminance
  int sh_bands = 0;          // sh: highest band L (0 = from the lobe and the tolerance)
  int sh_window = 0;         // sh: 0 none, 1 Hanning, 2 Lanczos (sh.h ShWindow) against ringing
  int samples = 256;         // sampled: samples per output texel
  bool filtered_importance = false; // sampled: lobe-only Krivanek & Colbert 2008 filtered lookups
  std::uint32_t seed = 1;
  double neglect = 1e-5;     // exact-sum support truncation (exact.h)
  // The accuracy check against the exact sum at probe directions: a uniform set and sets
  // where errors concentrate (around the brightest texels, at the output's largest
  // curvature, at the poles and on the seam, at an sh map's largest truncated bands), then
  // a pattern search from the eight worst. Off: no measured numbers, only the expected
  // error.
  bool verify = true;
  int probes = 256;
  // Sources with more texels than this are checked against a coarser level of the
  // spot-free map plus the spots at full resolution, for lobes wide enough
  // (check_reference.h), and the difference to the full sum, measured at eight probes, is
  // added to the stated error. 2^17 is a 512 x 256 map: the full sums took 9 s at 4096
  // wide and 36 s at 8192 wide for eight lobes, growing with the texels; against the coarser
  // reference, 1.1 s and 2.3 s, and the reference differed from the full sum by at most
  // 0.007% of the peak on the blender-data maps.
  double check_full_texels = 131072.0;
};

struct AccuracyReport {
  Method method = Method::kExact;  // the method that made the map (never kAuto)
  std::string detail;     // e.g. "source level 3 (128x64) + 129 spots"
  std::string reason;     // why auto chose this
  int width = 0;
  int height = 0;
  int source_width = 0;   // the source level summed (pyramid, exact)
  int sh_bands = 0;
  int samples = 0;
  int spots = 0;
  double peak = 0;              // the largest luminance of the output
  double expected_error = 0;    // predicted max error / peak, before measuring
  // Whether the stated error (measured_max when verified, else expected_error) is within
  // the tolerance. Auto refines until it is; when it cannot (max_width, the work limit, or a
  // finer map no better), this is false and `reason` says why.
  bool tolerance_met = true;
  bool verified = false;
  int probes = 0;               // every direction summed: placed, truncation and climbed
  double measured_mean = 0;     // mean |luminance error| / peak at the placed probes
  double measured_max = 0;      // max |luminance error| / peak at the probes
  // Where the largest error was found: the probe's part of the set ("uniform", "spot",
  // "curvature", "pole", "seam", "horizon", "truncation"; probe_set.h), with ", refined"
  // when the climb from it found the worst, and its direction.
  std::string worst_site;
  Vec3 worst_direction{0, 0, 0};
  Reader reader = Reader::kBilinear;  // what the errors above were measured through
  double seconds = 0;           // time to make the map (without the check)
  double verify_seconds = 0;
  // The means of the map's first and last rows: EnvMap::lookup() blends toward them between
  // those rows' centres and the poles. Blender's Environment Texture and POV-Ray's image_map
  // wrap vertically instead (the value at a pole is half the first row plus half the last,
  // measured in Blender 3.4-5.0 and POV-Ray 3.7), so a reader that is to agree with the
  // report near the poles needs these (the addon's node group does).
  bool has_row_means = false;
  Rgb first_row_mean{0, 0, 0};
  Rgb last_row_mean{0, 0, 0};
};

struct PrefilteredMap {
  Lobe lobe;
  EnvMap map;
  AccuracyReport report;
};

// The default chain: diffuse, Phong 1, 4, 16, 64, 256, 1024, 4096 and the mirror.
std::vector<Lobe> default_chain();

// Prefilters `source` for every lobe, sharing the work between them (the spot split, the
// pyramid, the SH projection, the probe references). The maps are in the source's
// convention. Cancellable; throws Error. The map is taken by value and used as the call's
// working copy: a caller done with its map moves it in (std::move), and the call then holds
// one full-resolution map in all (issue 16: at 16384 x 8192 that is 1.5 GiB).
std::vector<PrefilteredMap> prefilter(EnvMap source, const std::vector<Lobe>& lobes,
                                      const PrefilterSettings& settings = {},
                                      const ProgressFn& progress = {});

}  // namespace ibl
