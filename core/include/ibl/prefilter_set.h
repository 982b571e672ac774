// A prefiltered set on disk: one map per lobe (Lobe::name() + ".exr") and manifest.json,
// written by `ibl prefilter` and by the C ABI alike, so both produce the same files, and
// read back to find maps that can be reused for an unchanged input.
//
// Writing follows three rules:
// 1. Nothing is replaced unless asked: check_prefilter_outputs() refuses (kFileExists) before
//    any work is done, and every file is written without replacing (save_envmap's hard link),
//    so a file that appears meanwhile is not lost either.
// 2. All maps are computed before any file is written (write_prefilter_set() takes finished
//    maps), and each file is written atomically (a temporary file, then a rename or link).
// 3. manifest.json is written last, atomically: its presence means every map it lists is
//    complete. When replacing, the old manifest is removed before the first map is replaced,
//    so a failure in between never leaves a manifest describing maps it did not make (which
//    would make reusable_maps() hand out maps of another input).
//
// manifest.json (the format `ibl prefilter` has always written):
//   source: {path, hash_fnv1a64, width, height}; convention; units; lobes (their formulas);
//   tolerance; method_requested; maps: [{file, lobe, kind, exponent (phong only), width,
//   height, method, detail, reason?, source_width, spots?, samples?, sh_bands?,
//   peak_luminance, expected_max_error, measured? {probes, mean_error, max_error, seconds},
//   seconds}]; seconds (the sum over the maps, without the accuracy check).
#pragma once

#include <string>
#include <vector>

#include "ibl/image_io.h"
#include "ibl/lobe.h"
#include "ibl/prefilter.h"

namespace ibl {

// What the manifest records about the input.
struct PrefilterSource {
  std::string path;  // as the caller named it: a file, "builtin:sky", ...
  std::string hash;  // file_content_hash() of the file, or map_content_hash() of the map
  int width = 0;
  int height = 0;
};

struct PrefilterSetOptions {
  bool overwrite = false;                    // replace existing maps and manifest
  PixelType pixel_type = PixelType::kFloat;  // of the map files
  // Recorded in the manifest: what the caller asked for (the maps record what ran).
  double tolerance = 0.005;
  std::string method_requested = "auto";
};

// The file of a lobe's map and of the manifest in `dir`.
std::string prefilter_map_path(const std::string& dir, const Lobe& lobe);
std::string prefilter_manifest_path(const std::string& dir);

// Creates `dir` (and its parents) if needed and, unless `overwrite`, refuses with
// Error(kFileExists) if a lobe's map or the manifest is there already. Also refuses
// (kInvalidArgument) an empty lobe list or a lobe listed twice (the second would overwrite
// the first's file). Call it before prefiltering so a refusal costs nothing.
// Throws Error(kWriteFailed) when the folder cannot be created.
void check_prefilter_outputs(const std::string& dir, const std::vector<Lobe>& lobes,
                             bool overwrite);

// Writes maps[i] to prefilter_map_path(dir, maps[i].lobe) and then the manifest (rules
// above); returns the map paths in the order of `maps`. Runs check_prefilter_outputs()
// itself, so it is safe to call alone. Throws Error (kFileExists, kWriteFailed, ...).
std::vector<std::string> write_prefilter_set(const std::string& dir,
                                             const std::vector<PrefilteredMap>& maps,
                                             const PrefilterSource& source,
                                             Convention convention,
                                             const PrefilterSetOptions& options = {});

// The manifest's text (what write_prefilter_set() writes), for callers that show it.
std::string prefilter_manifest_text(const std::vector<PrefilteredMap>& maps,
                                    const std::vector<std::string>& files,
                                    const PrefilterSource& source, Convention convention,
                                    const PrefilterSetOptions& options);

// One map of a manifest, as read back.
struct ManifestMap {
  std::string file;  // the file name inside the set's folder
  std::string path;  // dir / file
  Lobe lobe;
  int width = 0;
  int height = 0;
  std::string method;
  std::string detail;
  double peak_luminance = 0;
  double expected_max_error = 0;
  bool verified = false;  // "measured" present
  int probes = 0;
  double measured_mean = 0;
  double measured_max = 0;
  double seconds = 0;
};

struct PrefilterManifest {
  PrefilterSource source;
  std::string convention;
  double tolerance = 0;
  std::string method_requested;
  std::vector<ManifestMap> maps;
  double seconds = 0;
};

// Reads dir/manifest.json. Throws Error(kFileNotFound) if there is none,
// Error(kFileUnreadable) if it cannot be read, and Error(kTruncated, "truncated or corrupt")
// if it is not JSON or lacks a field the writer always writes.
PrefilterManifest read_prefilter_manifest(const std::string& dir);

// Which of `lobes` have a map in `dir` made from the input with this content hash: for each
// lobe, true if the manifest's source hash equals `source_hash`, it lists that lobe (same
// kind and exponent) and the map's file exists. A missing, unreadable or corrupt manifest
// means nothing can be reused (all false), never an error: the caller then makes the maps.
// The settings a map was made with (tolerance, method) are in read_prefilter_manifest() for
// callers that also want them to match.
std::vector<bool> reusable_maps(const std::string& dir, const std::string& source_hash,
                                const std::vector<Lobe>& lobes);

}  // namespace ibl
