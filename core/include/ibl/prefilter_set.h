// A prefiltered set on disk: one map per lobe (Lobe::name() + ".exr") and manifest.json,
// written by `ibl prefilter` and by the C ABI alike, so both produce the same files, and
// read back to find maps that can be reused for an unchanged input.
//
// Writing follows three rules:
// 1. Nothing is replaced unless asked: check_prefilter_outputs() refuses (kFileExists) before
//    any work is done, and every file is written without replacing (save_envmap's hard link),
//    so a file that appears meanwhile is not lost either.
// 2. All maps are computed before any file is written (write_prefilter_set() takes finished
//    maps), and the set is written as one AtomicFileSet (atomic_file.h): every map and the
//    manifest go to temporaries first and are moved in place only when all are complete, so a
//    failure part-way (a full disk, an error on the sixth map) leaves what was there before.
// 3. manifest.json goes in place last: its presence means every map it lists is complete,
//    and it records each map file's size and content hash. When replacing, the old manifest is removed before the first map is replaced,
//    so a failure in between never leaves a manifest describing maps it did not make (which
//    would make reusable_maps() hand out maps of another input).
//
// manifest.json (the format `ibl prefilter` has always written):
//   source: {path, hash_fnv1a64, width, height}; convention; units; lobes (their formulas);
//   tolerance; method_requested; maps: [{file, lobe, kind, exponent (phong only), width,
//   height, reader ("bilinear" | "cubic"; cubic files are width x file_height, the spline's
//   coefficients with rows_across_each_pole rows above and below, bspline_map.h), method, detail, reason?, source_width, spots?, samples?, sh_bands?,
//   peak_luminance, expected_max_error, measured? {probes, mean_error, max_error, seconds,
//   worst_at?, worst_direction?}, first_row_mean? [r,g,b], last_row_mean? [r,g,b] (the
//   values EnvMap::lookup() blends toward at the poles), file_bytes?, file_hash_fnv1a64?,
//   stored? {pixel_type, mantissa_bits, max_rounding (a fraction of each value, so of the
//   peak: what reading the file may add to the errors above)}, seconds}]; seconds (the sum
//   over the maps, without the accuracy check).
//
// The maps are EXR with PIZ compression; their values are rounded to stored_mantissa_bits()
// before they are written (map_storage.h), which makes them 2-3x smaller and 5x faster to
// write than every float bit under zip.
#pragma once

#include <cstdint>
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

// A map file as written: its size and file_content_hash(), and how its values were stored,
// recorded in the manifest.
struct MapFileRecord {
  std::int64_t bytes = -1;  // -1: not known (not written)
  std::string hash;
  // "float" or "half" (empty: not known). The values are rounded to `mantissa_bits` (23: all
  // of float's, 10: half's; map_storage.h): the file reads back within storage_rounding() of
  // the peak of what the check measured.
  std::string pixel_type;
  int mantissa_bits = 23;
};

// How the map of `lobe` is stored in a set: half has 10 mantissa bits; the mirror (the source
// itself) keeps all of float's; the other maps as many as the tolerance needs
// (storage_mantissa_bits(): 13 at 0.5%).
int stored_mantissa_bits(const Lobe& lobe, const PrefilterSetOptions& options);

// The manifest's text (what write_prefilter_set() writes), for callers that show it.
// `records`, if given, has one entry per map.
std::string prefilter_manifest_text(const std::vector<PrefilteredMap>& maps,
                                    const std::vector<std::string>& files,
                                    const PrefilterSource& source, Convention convention,
                                    const PrefilterSetOptions& options,
                                    const std::vector<MapFileRecord>& records = {});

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
  bool tolerance_met = true;  // "tolerance_met" (sets written before it was recorded: true)
  bool verified = false;  // "measured" present
  int probes = 0;
  double measured_mean = 0;
  double measured_max = 0;
  double seconds = 0;
  // Written when the map had them: empty or 0 otherwise.
  std::string reason;
  int source_width = 0;
  int spots = 0;
  int samples = 0;
  int sh_bands = 0;
  double verify_seconds = 0;
  std::string worst_site;  // measured.worst_at, when written
  Vec3 worst_direction{0, 0, 0};
  bool has_row_means = false;  // first_row_mean and last_row_mean, when written
  Rgb first_row_mean{0, 0, 0};
  Rgb last_row_mean{0, 0, 0};
  Reader reader = Reader::kBilinear;  // "reader" (sets written before it: bilinear)
  // file_bytes and file_hash_fnv1a64: the map file as written (file_content_hash()), so a
  // file replaced or changed since is never handed out as this lobe's map. -1 and empty in
  // sets written before they were recorded (then only the file's presence is checked).
  std::int64_t file_bytes = -1;
  std::string file_hash;
  // stored.pixel_type and stored.mantissa_bits (MapFileRecord); "" and 23 in sets written
  // before they were recorded (those stored every bit).
  std::string stored_pixel_type;
  int stored_mantissa_bits = 23;

  // The AccuracyReport the entry was written from.
  AccuracyReport report() const;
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
// kind and exponent) and the map's file exists with the size and content hash the manifest
// records. A missing, unreadable or corrupt manifest
// means nothing can be reused (all false), never an error: the caller then makes the maps.
// The settings a map was made with (tolerance, method) are in read_prefilter_manifest() for
// callers that also want them to match.
// Only maps made for `reader` count (a cubic map's file holds its spline's coefficients).
std::vector<bool> reusable_maps(const std::string& dir, const std::string& source_hash,
                                const std::vector<Lobe>& lobes, Reader reader = Reader::kBilinear);

// "Prefilter this map into this folder, reusing what is already there and valid": the one
// implementation behind `ibl prefilter`, `ibl render --maps`, the C ABI's
// ibl_prefilter_to_files() and so the Blender addon.
//
// A map in the folder is reused when the folder's manifest.json was made from an input with
// the same content hash (PrefilterSource::hash), at a tolerance no looser than asked, lists
// the lobe, and its file exists. The other lobes are prefiltered together (sharing the work,
// prefilter.h), all before any file is written; then they are written and the manifest is
// rewritten to list the reused maps and the new ones, by the three rules at the top (no map
// replaced unless `overwrite`, the old manifest removed before the first map is replaced, the
// new one written last). The manifest of a folder made from this same input is rewritten
// without `overwrite`: it only gains entries.
struct PrefilterFolderOptions {
  bool reuse = true;        // keep valid maps already in the folder (above); off: make them all
  bool read_reused = true;  // read the reused maps' pixels back into the result
  bool overwrite = false;   // replace map files that are not reused
  PixelType pixel_type = PixelType::kFloat;
};

struct PrefilterFolderResult {
  std::vector<PrefilteredMap> maps;  // one per lobe, in the order asked; a reused map's report
                                     // is the manifest's, its pixels empty unless read_reused;
                                     // a made float map holds the values its file holds
                                     // (rounded to stored_mantissa_bits()); a cubic map
                                     // holds its samples, its file their coefficients
  std::vector<std::string> paths;    // the map files, in the same order
  std::vector<bool> reused;          // per lobe
  std::size_t made_count() const;
};

// Throws Error: kInvalidArgument (no lobes, a lobe twice), kFileExists (a map to be made is
// there and not `overwrite`; nothing is written then), kWriteFailed, kCancelled, and the
// errors of prefilter(). `map` is taken by value as prefilter() takes it (move it in when done
// with it).
PrefilterFolderResult prefilter_into_folder(EnvMap map, const std::vector<Lobe>& lobes,
                                            const PrefilterSettings& settings,
                                            const std::string& dir, const PrefilterSource& source,
                                            const PrefilterFolderOptions& options = {},
                                            const ProgressFn& progress = {});

}  // namespace ibl
