#include "ibl/prefilter_set.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ibl/bspline_map.h"

#include "ibl/atomic_file.h"
#include "ibl/content_hash.h"
#include "ibl/error.h"
#include "ibl/map_storage.h"
#include "ibl/input_file.h"

namespace fs = std::filesystem;

namespace ibl {

namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

const char* kind_name(Lobe::Kind k) {
  switch (k) {
    case Lobe::Kind::kDiffuse: return "diffuse";
    case Lobe::Kind::kMirror: return "mirror";
    case Lobe::Kind::kGgx: return "ggx";
    case Lobe::Kind::kPhong: break;
  }
  return "phong";
}

bool same_lobe(const Lobe& a, const Lobe& b) {
  if (a.kind != b.kind) return false;
  // Diffuse and mirror have fixed exponents; a Phong lobe is defined by its own, GGX by its
  // roughness.
  if (a.kind == Lobe::Kind::kGgx) return a.roughness == b.roughness;
  return a.kind != Lobe::Kind::kPhong || a.exponent == b.exponent;
}

// A manifest entry that can stand for `lobe`'s map in `dir`: the same lobe, its file there
// under the name the writer gives it (so a hand-edited manifest cannot point elsewhere).
// Its reader must be the one asked for: a cubic map's file holds spline coefficients, which a
// bilinear reader would show as a sharpened map, and a bilinear map read by the spline blurs.
// The mirror, the source itself, is bilinear for every reader (prefilter.h).
bool entry_usable(const ManifestMap& mm, const std::string& dir, const Lobe& lobe, Reader reader) {
  std::error_code ec;
  const Reader made_for = lobe.kind == Lobe::Kind::kMirror ? Reader::kBilinear : reader;
  if (!same_lobe(mm.lobe, lobe) || mm.reader != made_for || !fs::is_regular_file(mm.path, ec) ||
      mm.file != fs::path(prefilter_map_path(dir, lobe)).filename().string()) {
    return false;
  }
  // The file must be the one written: same size (cheap, first) and same content hash.
  if (mm.file_bytes >= 0) {
    const std::uintmax_t bytes = fs::file_size(mm.path, ec);
    if (ec || bytes != static_cast<std::uintmax_t>(mm.file_bytes)) return false;
  }
  if (!mm.file_hash.empty()) {
    try {
      if (file_content_hash(mm.path) != mm.file_hash) return false;
    } catch (const Error&) {
      return false;
    }
  }
  return true;
}

nlohmann::json map_json(const PrefilteredMap& pm, const std::string& file, const MapFileRecord& record) {
  const AccuracyReport& r = pm.report;
  nlohmann::json j;
  j["file"] = file;
  if (record.bytes >= 0) {
    j["file_bytes"] = record.bytes;
    j["file_hash_fnv1a64"] = record.hash;
  }
  if (!record.pixel_type.empty()) {
    j["stored"] = {{"pixel_type", record.pixel_type},
                   {"mantissa_bits", record.mantissa_bits},
                   {"max_rounding", storage_rounding(record.mantissa_bits)}};
  }
  j["lobe"] = pm.lobe.name();
  j["kind"] = kind_name(pm.lobe.kind);
  if (pm.lobe.kind == Lobe::Kind::kPhong) j["exponent"] = pm.lobe.exponent;
  if (pm.lobe.kind == Lobe::Kind::kGgx) j["roughness"] = pm.lobe.roughness;
  j["width"] = r.width;
  j["height"] = r.height;
  j["reader"] = reader_name(r.reader);
  if (r.reader == Reader::kCubic) {
    // The file is width x file_height: the coefficients, with this many rows across each
    // pole above the first row and below the last (bspline_map.h).
    j["file_height"] = r.height + 2 * BsplineMap::kPadRows;
    j["rows_across_each_pole"] = BsplineMap::kPadRows;
  }
  j["method"] = method_name(r.method);
  j["detail"] = r.detail;
  if (!r.reason.empty()) j["reason"] = r.reason;
  j["source_width"] = r.source_width;
  if (r.spots) j["spots"] = r.spots;
  if (r.samples) j["samples"] = r.samples;
  if (r.sh_bands) j["sh_bands"] = r.sh_bands;
  j["peak_luminance"] = r.peak;
  j["expected_max_error"] = r.expected_error;
  j["tolerance_met"] = r.tolerance_met;
  if (r.verified) {
    j["measured"] = {{"probes", r.probes},
                     {"mean_error", r.measured_mean},
                     {"max_error", r.measured_max},
                     {"seconds", r.verify_seconds}};
    if (!r.worst_site.empty()) {
      j["measured"]["worst_at"] = r.worst_site;
      j["measured"]["worst_direction"] = {r.worst_direction.x, r.worst_direction.y, r.worst_direction.z};
    }
  }
  if (r.has_row_means) {
    const Rgb& a = r.first_row_mean;
    const Rgb& b = r.last_row_mean;
    j["first_row_mean"] = {a.x, a.y, a.z};
    j["last_row_mean"] = {b.x, b.y, b.z};
  }
  j["seconds"] = r.seconds;
  return j;
}

[[noreturn]] void corrupt(const std::string& path, const std::string& what) {
  throw Error(ErrorCode::kTruncated, quoted(path) + ": not a valid prefilter manifest (" + what + ")");
}

// The field `key` of object `j`, of the JSON type the writer gives it.
const nlohmann::json& field(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.is_object()) corrupt(path, "expected an object holding '" + std::string(key) + "'");
  const auto it = j.find(key);
  if (it == j.end()) corrupt(path, "no '" + std::string(key) + "'");
  return *it;
}

std::string string_field(const nlohmann::json& j, const char* key, const std::string& path) {
  const nlohmann::json& v = field(j, key, path);
  if (!v.is_string()) corrupt(path, "'" + std::string(key) + "' is not a string");
  return v.get<std::string>();
}

double number_field(const nlohmann::json& j, const char* key, const std::string& path) {
  const nlohmann::json& v = field(j, key, path);
  if (!v.is_number()) corrupt(path, "'" + std::string(key) + "' is not a number");
  return v.get<double>();
}

int int_field(const nlohmann::json& j, const char* key, const std::string& path) {
  const nlohmann::json& v = field(j, key, path);
  if (!v.is_number_integer()) corrupt(path, "'" + std::string(key) + "' is not an integer");
  return v.get<int>();
}

Rgb rgb_field(const nlohmann::json& j, const char* key, const std::string& path) {
  const nlohmann::json& v = field(j, key, path);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
    corrupt(path, "'" + std::string(key) + "' is not three numbers");
  }
  return Rgb(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
}

Lobe lobe_of(const nlohmann::json& m, const std::string& path) {
  const std::string kind = string_field(m, "kind", path);
  if (kind == "diffuse") return Lobe::diffuse();
  if (kind == "mirror") return Lobe::mirror();
  if (kind == "ggx") {
    const double r = number_field(m, "roughness", path);
    if (!(r >= kMinGgxRoughness && r <= 1.0)) corrupt(path, "a GGX roughness outside [0.02, 1]");
    return Lobe::ggx(r);
  }
  if (kind != "phong") corrupt(path, "unknown lobe kind '" + kind + "'");
  const double n = number_field(m, "exponent", path);
  if (!(n >= 0)) corrupt(path, "a Phong exponent below 0");
  return Lobe::phong(n);
}

}  // namespace

std::string prefilter_map_path(const std::string& dir, const Lobe& lobe) {
  return (fs::path(dir) / (lobe.name() + ".exr")).string();
}

std::string prefilter_manifest_path(const std::string& dir) {
  return (fs::path(dir) / "manifest.json").string();
}

void check_prefilter_outputs(const std::string& dir, const std::vector<Lobe>& lobes,
                             bool overwrite) {
  if (dir.empty()) throw Error(ErrorCode::kInvalidArgument, "no output folder given");
  if (lobes.empty()) throw Error(ErrorCode::kInvalidArgument, "no lobes to prefilter");
  for (std::size_t i = 0; i < lobes.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (lobes[k].name() == lobes[i].name()) {
        throw Error(ErrorCode::kInvalidArgument,
                    "lobe '" + lobes[i].name() + "' is listed twice (its map would be written twice)");
      }
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(ErrorCode::kWriteFailed, "cannot create " + quoted(dir) + ": " + ec.message());
  if (!fs::is_directory(dir, ec)) {
    throw Error(ErrorCode::kWriteFailed, quoted(dir) + " is not a folder");
  }
  if (overwrite) return;
  std::vector<std::string> files;
  for (const Lobe& l : lobes) files.push_back(prefilter_map_path(dir, l));
  files.push_back(prefilter_manifest_path(dir));
  for (const std::string& f : files) {
    if (fs::exists(f, ec)) {
      throw Error(ErrorCode::kFileExists, quoted(f) + " already exists; not replacing it");
    }
  }
}

std::string prefilter_manifest_text(const std::vector<PrefilteredMap>& maps,
                                    const std::vector<std::string>& files,
                                    const PrefilterSource& source, Convention convention,
                                    const PrefilterSetOptions& options,
                                    const std::vector<MapFileRecord>& records) {
  if (files.size() != maps.size() || (!records.empty() && records.size() != maps.size())) {
    throw Error(ErrorCode::kInvalidArgument, "prefilter_manifest_text: one file name per map");
  }
  nlohmann::json manifest;
  manifest["source"] = {{"path", source.path}, {"hash_fnv1a64", source.hash},
                        {"width", source.width}, {"height", source.height}};
  manifest["convention"] = convention_name(convention);
  manifest["units"] = "radiance; diffuse stores E/pi (a white Lambertian surface's radiance)";
  manifest["lobes"] = {{"diffuse", "max(0, n.w) / pi around the normal n"},
                       {"phong", "(n+1)/(2 pi) max(0, r.w)^n around the reflection vector r"},
                       {"mirror", "the source map itself"}};
  manifest["tolerance"] = options.tolerance;
  manifest["method_requested"] = options.method_requested;
  manifest["maps"] = nlohmann::json::array();
  double total_seconds = 0;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    manifest["maps"].push_back(map_json(maps[i], fs::path(files[i]).filename().string(),
                                        records.empty() ? MapFileRecord{} : records[i]));
    total_seconds += maps[i].report.seconds;
  }
  manifest["seconds"] = total_seconds;
  return manifest.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

namespace {

// Rounds a float map to what its file will hold (half is rounded by the writer itself). A
// cubic map's file holds its coefficients, rounded when they are written (write_set): its
// samples stay as made.
void round_stored(PrefilteredMap& m, const PrefilterSetOptions& options) {
  if (m.report.reader == Reader::kCubic) return;
  if (options.pixel_type == PixelType::kFloat) round_mantissa(m.map, stored_mantissa_bits(m.lobe, options));
}

// Writes the maps with write[i] set (the others are already in place) and then the manifest
// listing all of them (rules 2 and 3 of the header). `replace_manifest`: an old manifest may be
// replaced even without options.overwrite (it describes this same input).
// `records` holds, for the maps not written (write[i] false), what the old manifest recorded.
std::vector<std::string> write_set(const std::string& dir, const std::vector<PrefilteredMap>& maps,
                                   const std::vector<bool>& write, std::vector<MapFileRecord> records,
                                   const PrefilterSource& source, Convention convention,
                                   const PrefilterSetOptions& options, bool replace_manifest) {
  std::vector<std::string> files;
  for (const PrefilteredMap& m : maps) files.push_back(prefilter_map_path(dir, m.lobe));
  records.resize(maps.size());
  // Rule 2: every map to its temporary first; nothing under a final name changes yet.
  AtomicFileSet set(options.overwrite);
  SaveOptions save;
  save.overwrite = options.overwrite;
  save.pixel_type = options.pixel_type;
  std::vector<std::pair<std::size_t, AtomicFile*>> members;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    if (write[i]) members.emplace_back(i, &set.add(files[i]));
  }
  // The files are independent (each its own temporary, writer and proxy), so they are
  // compressed and hashed in parallel: PIZ's Huffman coding is one thread a file, and the two
  // largest maps of a chain took most of the writing one after the other.
  tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t k) {
    const std::size_t i = members[k].first;
    AtomicFile& file = *members[k].second;
    // The callers have rounded the maps to stored_mantissa_bits() (write_prefilter_set,
    // prefilter_into_folder), so what is recorded here is what the file holds.
    if (maps[i].report.reader == Reader::kCubic) {
      EnvMap coefficients = BsplineMap(maps[i].map).coefficients();
      if (options.pixel_type == PixelType::kFloat) round_mantissa(coefficients, stored_mantissa_bits(maps[i].lobe, options));
      SaveOptions marked = save;
      marked.layout = kBsplineLayout;
      write_envmap(file, coefficients, marked);
    } else {
      write_envmap(file, maps[i].map, save);
    }
    records[i].pixel_type = options.pixel_type == PixelType::kHalf ? "half" : "float";
    records[i].mantissa_bits = stored_mantissa_bits(maps[i].lobe, options);
    std::error_code ec;
    records[i].bytes = static_cast<std::int64_t>(fs::file_size(file.temporary_path(), ec));
    if (ec) file.fail("cannot read back the written size (" + ec.message() + ")");
    records[i].hash = file_content_hash(file.temporary_path());
  });
  const std::string text = prefilter_manifest_text(maps, files, source, convention, options, records);
  const std::string manifest_path = prefilter_manifest_path(dir);
  const bool replace = options.overwrite || replace_manifest;
  set.add(manifest_path, replace).write(text.data(), text.size());
  if (replace) {
    // Rule 3: from here until the new manifest is in place, the folder has no manifest.
    std::error_code ec;
    fs::remove(manifest_path, ec);
    if (ec) {
      throw Error(ErrorCode::kWriteFailed,
                  "cannot remove the old " + quoted(manifest_path) + ": " + ec.message());
    }
  }
  set.commit();
  return files;
}

// The manifest of `dir` if it was made from `hash` at a tolerance no looser than `tolerance`.
bool matching_manifest(const std::string& dir, const std::string& hash, double tolerance,
                       PrefilterManifest* out) {
  try {
    *out = read_prefilter_manifest(dir);
  } catch (const Error&) {
    return false;  // none, unreadable or corrupt: nothing to reuse, the maps are made again
  }
  return !hash.empty() && out->source.hash == hash && out->tolerance <= tolerance * (1 + 1e-9);
}

}  // namespace

std::vector<std::string> write_prefilter_set(const std::string& dir,
                                             const std::vector<PrefilteredMap>& maps,
                                             const PrefilterSource& source,
                                             Convention convention,
                                             const PrefilterSetOptions& options) {
  std::vector<Lobe> lobes;
  for (const PrefilteredMap& m : maps) {
    if (m.map.empty()) {
      throw Error(ErrorCode::kInvalidArgument, "the map of lobe '" + m.lobe.name() + "' is empty");
    }
    lobes.push_back(m.lobe);
  }
  check_prefilter_outputs(dir, lobes, options.overwrite);
  std::vector<PrefilteredMap> stored = maps;
  for (PrefilteredMap& m : stored) round_stored(m, options);
  return write_set(dir, stored, std::vector<bool>(stored.size(), true), {}, source, convention,
                   options, false);
}

int stored_mantissa_bits(const Lobe& lobe, const PrefilterSetOptions& options) {
  if (options.pixel_type == PixelType::kHalf) return 10;
  if (lobe.kind == Lobe::Kind::kMirror) return 23;
  return storage_mantissa_bits(options.tolerance);
}

std::size_t PrefilterFolderResult::made_count() const {
  std::size_t n = 0;
  for (bool r : reused) n += r ? 0 : 1;
  return n;
}

PrefilterFolderResult prefilter_into_folder(EnvMap map, const std::vector<Lobe>& lobes,
                                            const PrefilterSettings& settings,
                                            const std::string& dir, const PrefilterSource& source,
                                            const PrefilterFolderOptions& options,
                                            const ProgressFn& progress) {
  // Validates the lobes and creates the folder; with overwrite it refuses nothing.
  check_prefilter_outputs(dir, lobes, true);
  PrefilterFolderResult out;
  out.maps.resize(lobes.size());
  out.reused.assign(lobes.size(), false);
  PrefilterManifest old;
  const bool matched = options.reuse && matching_manifest(dir, source.hash, settings.tolerance, &old);
  std::vector<Lobe> missing;
  std::vector<MapFileRecord> reused_record(lobes.size());
  for (std::size_t i = 0; i < lobes.size(); ++i) {
    out.maps[i].lobe = lobes[i];
    for (const ManifestMap& mm : old.maps) {
      if (matched && entry_usable(mm, dir, lobes[i], settings.reader)) {
        out.reused[i] = true;
        out.maps[i].report = mm.report();
        reused_record[i] = {mm.file_bytes, mm.file_hash, mm.stored_pixel_type, mm.stored_mantissa_bits};
        break;
      }
    }
    if (!out.reused[i]) missing.push_back(lobes[i]);
  }
  // Rule 1, before any work: a map to be made must not replace a file unless asked, and a
  // manifest that is not this input's is not ours to replace either.
  if (!options.overwrite) {
    std::vector<std::string> taken;
    for (const Lobe& l : missing) taken.push_back(prefilter_map_path(dir, l));
    if (!matched) taken.push_back(prefilter_manifest_path(dir));
    for (const std::string& f : taken) {
      std::error_code ec;
      if (fs::exists(f, ec)) {
        const bool listed = matched && std::any_of(old.maps.begin(), old.maps.end(), [&](const ManifestMap& mm) {
          return mm.path == f;
        });
        const auto other = std::find_if(old.maps.begin(), old.maps.end(), [&](const ManifestMap& mm) {
          return mm.path == f && mm.lobe.kind != Lobe::Kind::kMirror && mm.reader != settings.reader;
        });
        const std::string why =
            matched && other != old.maps.end()
                ? std::string(" was made for the ") + reader_name(other->reader) + " reader, not the " +
                      reader_name(settings.reader) + " one asked for"
                : listed ? " differs from what " + quoted(prefilter_manifest_path(dir)) + " records (changed since it was written)"
                         : std::string(" already exists");
        throw Error(ErrorCode::kFileExists, quoted(f) + why + "; not replacing it");
      }
    }
  }
  if (!missing.empty()) {
    const Convention convention = map.convention();
    std::vector<PrefilteredMap> made = prefilter(std::move(map), missing, settings, progress);
    std::size_t k = 0;
    for (std::size_t i = 0; i < lobes.size(); ++i) {
      if (!out.reused[i]) out.maps[i] = std::move(made[k++]);
    }
    PrefilterSetOptions set;
    set.overwrite = options.overwrite;
    set.pixel_type = options.pixel_type;
    set.tolerance = settings.tolerance;
    set.method_requested = method_name(settings.method);
    for (std::size_t i = 0; i < lobes.size(); ++i) {
      if (!out.reused[i]) round_stored(out.maps[i], set);
    }
    // The manifest lists the new maps, the reused ones and, from a manifest of this same
    // input, the maps of other lobes that are still there (a later call may want them).
    // Moved in and back out after writing: a copy held every map twice (60 MB at 1k).
    std::vector<PrefilteredMap> listed = std::move(out.maps);
    std::vector<bool> write(lobes.size());
    std::vector<MapFileRecord> records(lobes.size());
    for (std::size_t i = 0; i < lobes.size(); ++i) {
      write[i] = !out.reused[i];
      records[i] = reused_record[i];
    }
    for (const ManifestMap& mm : old.maps) {
      const bool asked = std::any_of(lobes.begin(), lobes.end(), [&](const Lobe& l) { return same_lobe(l, mm.lobe); });
      if (!matched || asked || !entry_usable(mm, dir, mm.lobe, mm.reader)) continue;
      listed.push_back({mm.lobe, EnvMap(), mm.report()});
      write.push_back(false);
      records.push_back({mm.file_bytes, mm.file_hash, mm.stored_pixel_type, mm.stored_mantissa_bits});
    }
    write_set(dir, listed, write, records, source, convention, set, matched);
    listed.resize(lobes.size());
    out.maps = std::move(listed);
    for (const Lobe& l : lobes) out.paths.push_back(prefilter_map_path(dir, l));
  } else {
    for (const Lobe& l : lobes) out.paths.push_back(prefilter_map_path(dir, l));
    if (progress && !progress(1.0)) throw Error(ErrorCode::kCancelled, "prefilter cancelled");
  }
  if (options.read_reused) {
    for (std::size_t i = 0; i < lobes.size(); ++i) {
      if (!out.reused[i]) continue;
      const AccuracyReport& r = out.maps[i].report;
      LoadOptions load;
      load.keep_negative = r.reader == Reader::kCubic;  // coefficients are signed
      out.maps[i].map = load_envmap(out.paths[i], load).map;
      if (r.reader == Reader::kCubic) {
        // the samples again, from the coefficients the file holds
        try {
          out.maps[i].map = BsplineMap::from_coefficients(std::move(out.maps[i].map)).samples();
        } catch (const Error& e) {
          throw Error(ErrorCode::kTruncated, "'" + out.paths[i] + "': " + e.what());
        }
      }
      if (out.maps[i].map.width() != r.width || out.maps[i].map.height() != r.height) {
        throw Error(ErrorCode::kTruncated,
                    ("'" + out.paths[i] + "'") + ": is " + std::to_string(out.maps[i].map.width()) + "x" +
                        std::to_string(out.maps[i].map.height()) + " but " +
                        quoted(prefilter_manifest_path(dir)) + " records " + std::to_string(r.width) +
                        "x" + std::to_string(r.height));
      }
    }
  }
  return out;
}

AccuracyReport ManifestMap::report() const {
  AccuracyReport r;
  r.method = parse_method(method);
  r.detail = detail;
  r.reason = reason;
  r.width = width;
  r.height = height;
  r.source_width = source_width;
  r.sh_bands = sh_bands;
  r.samples = samples;
  r.spots = spots;
  r.peak = peak_luminance;
  r.expected_error = expected_max_error;
  r.tolerance_met = tolerance_met;
  r.verified = verified;
  r.probes = probes;
  r.measured_mean = measured_mean;
  r.measured_max = measured_max;
  r.seconds = seconds;
  r.verify_seconds = verify_seconds;
  r.worst_site = worst_site;
  r.worst_direction = worst_direction;
  r.reader = reader;
  r.has_row_means = has_row_means;
  r.first_row_mean = first_row_mean;
  r.last_row_mean = last_row_mean;
  return r;
}

PrefilterManifest read_prefilter_manifest(const std::string& dir) {
  const std::string path = prefilter_manifest_path(dir);
  // A manifest is a few KB per map; 16 MB is far beyond any real one.
  const std::string text = read_input_file(path, std::int64_t{16} << 20, "prefilter manifest");

  // Parse without exceptions: a parse error is the file's fault, not an internal one.
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) corrupt(path, "not JSON");
  PrefilterManifest m;
  const nlohmann::json& src = field(j, "source", path);
  m.source.path = string_field(src, "path", path);
  m.source.hash = string_field(src, "hash_fnv1a64", path);
  m.source.width = int_field(src, "width", path);
  m.source.height = int_field(src, "height", path);
  m.convention = string_field(j, "convention", path);
  m.tolerance = number_field(j, "tolerance", path);
  m.method_requested = string_field(j, "method_requested", path);
  m.seconds = number_field(j, "seconds", path);
  const nlohmann::json& maps = field(j, "maps", path);
  if (!maps.is_array()) corrupt(path, "'maps' is not a list");
  for (const nlohmann::json& e : maps) {
    ManifestMap mm;
    mm.file = string_field(e, "file", path);
    // A manifest names files inside its own folder; anything else is not ours to hand out.
    if (mm.file.empty() || fs::path(mm.file).filename().string() != mm.file || mm.file == "." ||
        mm.file == "..") {
      corrupt(path, "map file '" + mm.file + "' is not a plain file name");
    }
    mm.path = (fs::path(dir) / mm.file).string();
    mm.lobe = lobe_of(e, path);
    mm.width = int_field(e, "width", path);
    mm.height = int_field(e, "height", path);
    mm.method = string_field(e, "method", path);
    try {
      parse_method(mm.method);
    } catch (const Error&) {
      corrupt(path, "unknown method '" + mm.method + "'");
    }
    mm.detail = string_field(e, "detail", path);
    mm.peak_luminance = number_field(e, "peak_luminance", path);
    mm.expected_max_error = number_field(e, "expected_max_error", path);
    if (e.contains("tolerance_met")) {
      if (!e["tolerance_met"].is_boolean()) corrupt(path, "'tolerance_met' is not true or false");
      mm.tolerance_met = e["tolerance_met"].get<bool>();
    }
    mm.seconds = number_field(e, "seconds", path);
    const auto measured = e.find("measured");
    if (measured != e.end()) {
      mm.verified = true;
      mm.probes = int_field(*measured, "probes", path);
      mm.measured_mean = number_field(*measured, "mean_error", path);
      mm.measured_max = number_field(*measured, "max_error", path);
      mm.verify_seconds = number_field(*measured, "seconds", path);
      // Written since the check states where its worst probe was (older sets lack it).
      if (measured->contains("worst_at")) mm.worst_site = string_field(*measured, "worst_at", path);
      if (measured->contains("worst_direction")) {
        const nlohmann::json& d = (*measured)["worst_direction"];
        if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number() || !d[2].is_number()) {
          corrupt(path, "'worst_direction' is not three numbers");
        }
        mm.worst_direction = Vec3(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
      }
    }
    // Written only when the map has them.
    if (e.contains("reason")) mm.reason = string_field(e, "reason", path);
    if (e.contains("source_width")) mm.source_width = int_field(e, "source_width", path);
    if (e.contains("spots")) mm.spots = int_field(e, "spots", path);
    if (e.contains("samples")) mm.samples = int_field(e, "samples", path);
    if (e.contains("sh_bands")) mm.sh_bands = int_field(e, "sh_bands", path);
    if (e.contains("file_bytes")) {
      const nlohmann::json& b = e["file_bytes"];
      if (!b.is_number_integer() || b.get<std::int64_t>() < 0) corrupt(path, "'file_bytes' is not a size");
      mm.file_bytes = b.get<std::int64_t>();
      mm.file_hash = string_field(e, "file_hash_fnv1a64", path);
    }
    if (e.contains("stored")) {
      const nlohmann::json& st = e["stored"];
      mm.stored_pixel_type = string_field(st, "pixel_type", path);
      if (mm.stored_pixel_type != "float" && mm.stored_pixel_type != "half") {
        corrupt(path, "'stored.pixel_type' is neither float nor half");
      }
      mm.stored_mantissa_bits = int_field(st, "mantissa_bits", path);
      if (mm.stored_mantissa_bits < 0 || mm.stored_mantissa_bits > 23) {
        corrupt(path, "'stored.mantissa_bits' is not 0 to 23");
      }
    }
    // Sets written before the reader was recorded were all bilinear.
    if (e.contains("reader")) {
      if (!e["reader"].is_string()) corrupt(path, "a map's reader is not a string");
      const std::string name = e["reader"].get<std::string>();
      if (name != "bilinear" && name != "cubic") corrupt(path, "unknown reader '" + name + "'");
      mm.reader = parse_reader(name);
    }
    if (e.contains("first_row_mean") && e.contains("last_row_mean")) {
      mm.has_row_means = true;
      mm.first_row_mean = rgb_field(e, "first_row_mean", path);
      mm.last_row_mean = rgb_field(e, "last_row_mean", path);
    }
    m.maps.push_back(std::move(mm));
  }
  return m;
}

std::vector<bool> reusable_maps(const std::string& dir, const std::string& source_hash,
                                const std::vector<Lobe>& lobes, Reader reader) {
  std::vector<bool> out(lobes.size(), false);
  PrefilterManifest m;
  try {
    m = read_prefilter_manifest(dir);
  } catch (const Error&) {
    return out;  // no usable manifest: nothing to reuse (see the header)
  }
  if (source_hash.empty() || m.source.hash != source_hash) return out;
  for (std::size_t i = 0; i < lobes.size(); ++i) {
    for (const ManifestMap& mm : m.maps) {
      if (entry_usable(mm, dir, lobes[i], reader)) {
        out[i] = true;
        break;
      }
    }
  }
  return out;
}

}  // namespace ibl
