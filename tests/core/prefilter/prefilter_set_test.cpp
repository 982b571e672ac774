// prefilter_set: writing a set (maps, then the manifest), reading the manifest back, and
// which maps can be reused.
#include "ibl/prefilter_set.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <string>
#include <vector>

#include "ibl/content_hash.h"
#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/map_storage.h"
#include "ibl/sky.h"
#include "test_helpers.h"

namespace fs = std::filesystem;

namespace ibl {
namespace {

using test::code_of;

std::string fresh_dir(const std::string& name) { return test::fresh_dir("prefilter_set", name); }

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// A small set shared by the tests: the sky at 64 x 32, three lobes, exact at width 32.
const std::vector<PrefilteredMap>& small_set() {
  static const std::vector<PrefilteredMap> maps = [] {
    PrefilterSettings s;
    s.method = Method::kExact;
    s.width = 32;
    s.probes = 32;
    return prefilter(make_sky(64, 32), {Lobe::diffuse(), Lobe::phong(6.5), Lobe::mirror()}, s);
  }();
  return maps;
}

PrefilterSource sky_source() {
  PrefilterSource src;
  src.path = "builtin:sky";
  src.hash = map_content_hash(make_sky(64, 32));
  src.width = 64;
  src.height = 32;
  return src;
}

TEST(PrefilterSet, PathsAreTheLobeNames) {
  EXPECT_EQ(fs::path(prefilter_map_path("d", Lobe::phong(64))), fs::path("d") / "phong_64.exr");
  EXPECT_EQ(fs::path(prefilter_map_path("d", Lobe::diffuse())), fs::path("d") / "diffuse.exr");
  EXPECT_EQ(fs::path(prefilter_manifest_path("d")), fs::path("d") / "manifest.json");
}

TEST(PrefilterSet, WriteThenReadBack) {
  const std::string dir = fresh_dir("roundtrip");
  PrefilterSetOptions o;
  o.tolerance = 0.02;
  o.method_requested = "exact";
  const std::vector<std::string> files = write_prefilter_set(dir, small_set(), sky_source(), Convention::kBlender, o);
  ASSERT_EQ(files.size(), 3u);
  for (const std::string& f : files) EXPECT_TRUE(fs::is_regular_file(f)) << f;
  // Only the maps and the manifest: no temporary file is left behind.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 4);

  const PrefilterManifest m = read_prefilter_manifest(dir);
  EXPECT_EQ(m.source.path, "builtin:sky");
  EXPECT_EQ(m.source.hash, sky_source().hash);
  EXPECT_EQ(m.source.width, 64);
  EXPECT_EQ(m.source.height, 32);
  EXPECT_EQ(m.convention, "blender");
  EXPECT_EQ(m.tolerance, 0.02);
  EXPECT_EQ(m.method_requested, "exact");
  ASSERT_EQ(m.maps.size(), 3u);
  double total = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const PrefilteredMap& pm = small_set()[i];
    const ManifestMap& mm = m.maps[i];
    EXPECT_EQ(mm.file, pm.lobe.name() + ".exr");
    EXPECT_EQ(fs::path(mm.path), fs::path(files[i]));
    EXPECT_EQ(mm.lobe.kind, pm.lobe.kind);
    EXPECT_EQ(mm.lobe.exponent, pm.lobe.exponent);  // 6.5 survives the JSON round trip
    EXPECT_EQ(mm.width, pm.report.width);
    EXPECT_EQ(mm.height, pm.report.height);
    EXPECT_EQ(mm.method, method_name(pm.report.method));
    EXPECT_EQ(mm.detail, pm.report.detail);
    EXPECT_EQ(mm.verified, pm.report.verified);
    EXPECT_EQ(mm.measured_max, pm.report.measured_max);
    EXPECT_EQ(mm.expected_max_error, pm.report.expected_error);
    total += pm.report.seconds;
    // Stored as float rounded to the bits the tolerance 0.02 needs (2^-12 <= 0.02/64), the
    // mirror with every bit.
    const bool mirror = pm.lobe.kind == Lobe::Kind::kMirror;
    EXPECT_EQ(mm.stored_pixel_type, "float");
    EXPECT_EQ(mm.stored_mantissa_bits, mirror ? 23 : 11) << mm.file;
    EnvMap stored = pm.map;
    round_mantissa(stored, mm.stored_mantissa_bits);
    const LoadedMap back = load_envmap(mm.path);
    ASSERT_EQ(back.map.width(), pm.map.width());
    for (std::size_t k = 0; k < 3 * back.map.texel_count(); ++k) {
      ASSERT_EQ(back.map.data()[k], stored.data()[k]) << mm.file << " " << k;
    }
  }
  EXPECT_DOUBLE_EQ(m.seconds, total);
}

TEST(PrefilterSet, ManifestHoldsTheCliFields) {
  const std::vector<std::string> files = {"diffuse.exr", "phong_6.5.exr", "mirror.exr"};
  const std::string text = prefilter_manifest_text(small_set(), files, sky_source(), Convention::kBlender, {});
  for (const char* key : {"\"source\"", "\"hash_fnv1a64\"", "\"convention\"", "\"units\"", "\"lobes\"",
                          "\"tolerance\"", "\"method_requested\"", "\"maps\"", "\"file\"", "\"lobe\"",
                          "\"kind\"", "\"exponent\"", "\"expected_max_error\"", "\"peak_luminance\"",
                          "\"measured\"", "\"mean_error\"", "\"max_error\"", "\"probes\"",
                          "\"source_width\"", "\"seconds\""}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  EXPECT_EQ(code_of([&] { prefilter_manifest_text(small_set(), {"a.exr"}, sky_source(), Convention::kBlender, {}); }),
            ErrorCode::kInvalidArgument);
}

TEST(PrefilterSet, RefusesToReplaceBeforeAnyWork) {
  const std::string dir = fresh_dir("refuse");
  const std::vector<Lobe> lobes = {Lobe::diffuse(), Lobe::phong(6.5)};
  check_prefilter_outputs(dir, lobes, false);  // creates the folder
  EXPECT_TRUE(fs::is_directory(dir));
  write_file(prefilter_map_path(dir, Lobe::phong(6.5)), "old");
  EXPECT_EQ(code_of([&] { check_prefilter_outputs(dir, lobes, false); }), ErrorCode::kFileExists);
  EXPECT_EQ(code_of([&] { check_prefilter_outputs(dir, lobes, true); }), ErrorCode::kOk);
  // The writer refuses too, and writes nothing then.
  EXPECT_EQ(code_of([&] { write_prefilter_set(dir, small_set(), sky_source(), Convention::kBlender, {}); }),
            ErrorCode::kFileExists);
  EXPECT_FALSE(fs::exists(prefilter_map_path(dir, Lobe::diffuse())));
  EXPECT_FALSE(fs::exists(prefilter_manifest_path(dir)));
  // A manifest alone also blocks.
  const std::string dir2 = fresh_dir("refuse_manifest");
  fs::create_directories(dir2);
  write_file(prefilter_manifest_path(dir2), "{}");
  EXPECT_EQ(code_of([&] { check_prefilter_outputs(dir2, lobes, false); }), ErrorCode::kFileExists);
}

TEST(PrefilterSet, RefusesBadLobeLists) {
  const std::string dir = fresh_dir("bad_lists");
  EXPECT_EQ(code_of([&] { check_prefilter_outputs(dir, {}, false); }), ErrorCode::kInvalidArgument);
  EXPECT_EQ(code_of([&] { check_prefilter_outputs(dir, {Lobe::phong(4), Lobe::phong(4)}, false); }),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(code_of([&] { check_prefilter_outputs("", {Lobe::diffuse()}, false); }), ErrorCode::kInvalidArgument);
  // A file where the folder should be.
  fs::create_directories(dir);
  write_file(dir + "/file", "x");
  EXPECT_EQ(code_of([&] { check_prefilter_outputs(dir + "/file", {Lobe::diffuse()}, false); }),
            ErrorCode::kWriteFailed);
}

// Rule 2: the set is staged whole before anything moves, so a failure part-way (here the
// second map's file cannot be replaced: a non-empty folder is in its place) leaves the old
// set as it was, its manifest still describing its maps byte for byte.
TEST(PrefilterSet, FailedReplaceLeavesTheOldSet) {
  const std::string dir = fresh_dir("stale");
  write_prefilter_set(dir, small_set(), sky_source(), Convention::kBlender, {});
  ASSERT_TRUE(fs::exists(prefilter_manifest_path(dir)));
  const std::string diffuse = prefilter_map_path(dir, Lobe::diffuse());
  const std::string before = file_content_hash(diffuse);
  const std::string blocked = prefilter_map_path(dir, Lobe::phong(6.5));
  fs::remove(blocked);
  fs::create_directories(fs::path(blocked) / "inside");
  PrefilterSetOptions o;
  o.overwrite = true;
  EXPECT_NE(code_of([&] { write_prefilter_set(dir, small_set(), sky_source(), Convention::kBlender, o); }),
            ErrorCode::kOk);
  ASSERT_TRUE(fs::exists(prefilter_manifest_path(dir)));
  EXPECT_EQ(file_content_hash(diffuse), before);
  EXPECT_EQ(reusable_maps(dir, sky_source().hash, {Lobe::diffuse()}), std::vector<bool>{true});
  // Nothing left behind: no temporaries beside the maps.
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
  }
}

// A map file replaced since the manifest was written (here by a 1x1 black image) is not the
// set's any more: never handed out for reuse, and not replaced without overwrite.
TEST(PrefilterSet, ChangedMapFileIsNotReused) {
  const std::string dir = fresh_dir("changed");
  write_prefilter_set(dir, small_set(), sky_source(), Convention::kBlender, {});
  ASSERT_EQ(reusable_maps(dir, sky_source().hash, {Lobe::diffuse()}), std::vector<bool>{true});
  const std::string diffuse = prefilter_map_path(dir, Lobe::diffuse());
  fs::remove(diffuse);
  save_envmap(diffuse, EnvMap(1, 1));
  EXPECT_EQ(reusable_maps(dir, sky_source().hash, {Lobe::diffuse()}), std::vector<bool>{false});
  // Same size, other bytes: the hash tells.
  const PrefilterManifest m = read_prefilter_manifest(dir);
  ASSERT_GE(m.maps[0].file_bytes, 0);
  std::string bytes(static_cast<std::size_t>(m.maps[0].file_bytes), 'x');
  fs::remove(diffuse);
  write_file(diffuse, bytes);
  EXPECT_EQ(reusable_maps(dir, sky_source().hash, {Lobe::diffuse()}), std::vector<bool>{false});
}

TEST(PrefilterSet, ReadErrors) {
  const std::string dir = fresh_dir("read_errors");
  EXPECT_EQ(code_of([&] { read_prefilter_manifest(dir); }), ErrorCode::kFileNotFound);
  fs::create_directories(dir);
  EXPECT_EQ(code_of([&] { read_prefilter_manifest(dir); }), ErrorCode::kFileNotFound);
  const std::string path = prefilter_manifest_path(dir);
  write_file(path, "{ not json");
  EXPECT_EQ(code_of([&] { read_prefilter_manifest(dir); }), ErrorCode::kTruncated);
  try {
    read_prefilter_manifest(dir);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
  }
  write_file(path, "[1, 2]");
  EXPECT_EQ(code_of([&] { read_prefilter_manifest(dir); }), ErrorCode::kTruncated);
  write_file(path, "{\"source\": {\"path\": \"x\"}}");
  EXPECT_EQ(code_of([&] { read_prefilter_manifest(dir); }), ErrorCode::kTruncated);

  // A valid manifest, then broken one field at a time.
  const std::vector<std::string> files = {"diffuse.exr", "phong_6.5.exr", "mirror.exr"};
  std::string good = prefilter_manifest_text(small_set(), files, sky_source(), Convention::kBlender, {});
  write_file(path, good);
  EXPECT_EQ(code_of([&] { read_prefilter_manifest(dir); }), ErrorCode::kOk);
  const auto broken = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    write_file(path, t);
    return code_of([&] { read_prefilter_manifest(dir); });
  };
  EXPECT_EQ(broken("\"file\": \"diffuse.exr\"", "\"file\": \"../diffuse.exr\""), ErrorCode::kTruncated);
  EXPECT_EQ(broken("\"file\": \"diffuse.exr\"", "\"file\": 3"), ErrorCode::kTruncated);
  EXPECT_EQ(broken("\"kind\": \"phong\"", "\"kind\": \"ggx\""), ErrorCode::kTruncated);
  EXPECT_EQ(broken("\"exponent\": 6.5", "\"exponent\": -2"), ErrorCode::kTruncated);
  EXPECT_EQ(broken("\"width\": 64", "\"width\": \"64\""), ErrorCode::kTruncated);
}

TEST(PrefilterSet, ReusableMaps) {
  const std::string dir = fresh_dir("reuse");
  const std::string hash = sky_source().hash;
  const std::vector<Lobe> ask = {Lobe::diffuse(), Lobe::phong(6.5), Lobe::phong(6.25), Lobe::phong(1),
                                 Lobe::mirror()};
  // Nothing there yet: nothing to reuse, and no error.
  EXPECT_EQ(reusable_maps(dir, hash, ask), std::vector<bool>(5, false));
  write_prefilter_set(dir, small_set(), sky_source(), Convention::kBlender, {});
  // Phong 1 is not diffuse (a different kernel), and 6.25 is not 6.5.
  EXPECT_EQ(reusable_maps(dir, hash, ask), (std::vector<bool>{true, true, false, false, true}));
  EXPECT_EQ(reusable_maps(dir, "0123456789abcdef", ask), std::vector<bool>(5, false));
  EXPECT_EQ(reusable_maps(dir, "", ask), std::vector<bool>(5, false));
  fs::remove(prefilter_map_path(dir, Lobe::mirror()));
  EXPECT_EQ(reusable_maps(dir, hash, ask), (std::vector<bool>{true, true, false, false, false}));
  write_file(prefilter_manifest_path(dir), "garbage");
  EXPECT_EQ(reusable_maps(dir, hash, ask), std::vector<bool>(5, false));
}

}  // namespace
}  // namespace ibl
