// prefilter_into_folder: what is reused (same input hash, tolerance no looser, file there),
// what is made, what is refused, and that reused maps are the very pixels written before.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "ibl/bspline_map.h"
#include "ibl/content_hash.h"
#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/prefilter_set.h"
#include "ibl/sky.h"
#include "test_helpers.h"

namespace fs = std::filesystem;

namespace ibl {
namespace {

using test::code_of;

std::string fresh_dir(const std::string& name) { return test::fresh_dir("prefilter_folder", name); }

struct Fixture {
  EnvMap sky = make_sky(64, 32);
  PrefilterSource source;
  PrefilterSettings settings;
  int calls = 0;  // progress callbacks seen: 0 when nothing was made
  Fixture() {
    source.path = "builtin:sky";
    source.hash = map_content_hash(sky);
    source.width = sky.width();
    source.height = sky.height();
    settings.method = Method::kExact;
    settings.width = 32;
    settings.probes = 16;
    settings.tolerance = 0.01;
  }
  PrefilterFolderResult run(const std::string& dir, const std::vector<Lobe>& lobes,
                            const PrefilterFolderOptions& o = {}) {
    calls = 0;
    return prefilter_into_folder(sky, lobes, settings, dir, source, o, [this](double f) {
      if (f < 1.0) ++calls;
      return true;
    });
  }
};

TEST(PrefilterFolder, ReusesWhatIsValidAndMakesTheRest) {
  Fixture fx;
  const std::string dir = fresh_dir("reuse");
  const PrefilterFolderResult first = fx.run(dir, {Lobe::diffuse(), Lobe::phong(16)});
  EXPECT_EQ(first.reused, (std::vector<bool>{false, false}));
  EXPECT_EQ(first.made_count(), 2u);
  EXPECT_GT(fx.calls, 0);

  // Asked again with one more lobe: the two are reused, bit for bit, and only Phong 64 made.
  const PrefilterFolderResult second = fx.run(dir, {Lobe::diffuse(), Lobe::phong(16), Lobe::phong(64)});
  EXPECT_EQ(second.reused, (std::vector<bool>{true, true, false}));
  ASSERT_EQ(second.maps.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    const EnvMap& a = first.maps[i].map;
    const EnvMap& b = second.maps[i].map;
    ASSERT_EQ(a.width(), b.width());
    for (std::size_t k = 0; k < 3 * a.texel_count(); ++k) ASSERT_EQ(a.data()[k], b.data()[k]);
    EXPECT_EQ(second.maps[i].report.measured_max, first.maps[i].report.measured_max);
    EXPECT_EQ(second.maps[i].report.method, Method::kExact);
  }
  const PrefilterManifest m = read_prefilter_manifest(dir);
  ASSERT_EQ(m.maps.size(), 3u);

  // Asked for one lobe only: nothing is made, and the manifest keeps listing the other two.
  const PrefilterFolderResult third = fx.run(dir, {Lobe::phong(64)});
  EXPECT_EQ(third.reused, std::vector<bool>{true});
  EXPECT_EQ(fx.calls, 0);
  EXPECT_EQ(read_prefilter_manifest(dir).maps.size(), 3u);
}

// The files hold the maps rounded to the bits the tolerance needs (13 at 0.5%), the returned
// maps are those very values, the mirror keeps every bit, and the manifest says so.
TEST(PrefilterFolder, FilesHoldTheRoundedMapsAndSaySo) {
  Fixture fx;
  fx.settings.tolerance = 0.005;
  const std::string dir = fresh_dir("stored");
  const std::vector<Lobe> lobes = {Lobe::diffuse(), Lobe::phong(16), Lobe::mirror()};
  const PrefilterFolderResult made = fx.run(dir, lobes);
  const std::vector<PrefilteredMap> exact = prefilter(fx.sky, lobes, fx.settings);
  const PrefilterManifest m = read_prefilter_manifest(dir);
  ASSERT_EQ(m.maps.size(), 3u);
  for (std::size_t i = 0; i < lobes.size(); ++i) {
    const bool mirror = lobes[i].kind == Lobe::Kind::kMirror;
    const EnvMap file = load_envmap(made.paths[i]).map;
    const EnvMap& ret = made.maps[i].map;
    const EnvMap& full = mirror ? fx.sky : exact[i].map;
    ASSERT_EQ(file.width(), ret.width());
    ASSERT_EQ(file.width(), full.width());
    double worst = 0;
    for (std::size_t k = 0; k < 3 * file.texel_count(); ++k) {
      ASSERT_EQ(file.data()[k], ret.data()[k]) << lobes[i].name();
      if (full.data()[k] != 0) worst = std::max(worst, std::fabs(double(file.data()[k]) / full.data()[k] - 1));
    }
    EXPECT_EQ(m.maps[i].stored_pixel_type, "float");
    EXPECT_EQ(m.maps[i].stored_mantissa_bits, mirror ? 23 : 13) << lobes[i].name();
    if (mirror) {
      EXPECT_EQ(worst, 0.0);
    } else {
      EXPECT_LE(worst, std::ldexp(1.0, -14)) << lobes[i].name();
      EXPECT_GT(worst, std::ldexp(1.0, -16)) << lobes[i].name();  // bits were dropped
    }
  }
}

TEST(PrefilterFolder, ATighterToleranceOrAnotherInputIsNotReused) {
  Fixture fx;
  const std::string dir = fresh_dir("invalid");
  fx.run(dir, {Lobe::diffuse()});
  fx.settings.tolerance = 0.001;  // tighter than the manifest's 0.01
  PrefilterFolderOptions o;
  o.overwrite = true;
  EXPECT_EQ(fx.run(dir, {Lobe::diffuse()}, o).reused, std::vector<bool>{false});
  fx.settings.tolerance = 0.05;   // looser: the 0.001 maps are good enough
  EXPECT_EQ(fx.run(dir, {Lobe::diffuse()}, o).reused, std::vector<bool>{true});
  fx.source.hash = "0123456789abcdef";  // another input
  EXPECT_EQ(fx.run(dir, {Lobe::diffuse()}, o).reused, std::vector<bool>{false});
  EXPECT_EQ(read_prefilter_manifest(dir).source.hash, "0123456789abcdef");
}

TEST(PrefilterFolder, AMissingFileIsMadeAgain) {
  Fixture fx;
  const std::string dir = fresh_dir("missing");
  fx.run(dir, {Lobe::diffuse(), Lobe::phong(4)});
  fs::remove(prefilter_map_path(dir, Lobe::phong(4)));
  const PrefilterFolderResult r = fx.run(dir, {Lobe::diffuse(), Lobe::phong(4)});
  EXPECT_EQ(r.reused, (std::vector<bool>{true, false}));
  EXPECT_TRUE(fs::is_regular_file(prefilter_map_path(dir, Lobe::phong(4))));
}

TEST(PrefilterFolder, RefusesToReplaceWhatItDoesNotReuse) {
  Fixture fx;
  const std::string dir = fresh_dir("refuse");
  fx.run(dir, {Lobe::diffuse()});
  fx.source.hash = "0123456789abcdef";
  // Another input's maps and manifest are the user's: refused, and nothing changed on disk.
  const std::uintmax_t before = fs::file_size(prefilter_manifest_path(dir));
  EXPECT_EQ(code_of([&] { fx.run(dir, {Lobe::diffuse()}); }), ErrorCode::kFileExists);
  EXPECT_EQ(fx.calls, 0);
  EXPECT_EQ(fs::file_size(prefilter_manifest_path(dir)), before);
  // Without reuse, even this input's own maps are refused unless overwrite.
  fx.source.hash = map_content_hash(fx.sky);
  PrefilterFolderOptions no_reuse;
  no_reuse.reuse = false;
  EXPECT_EQ(code_of([&] { fx.run(dir, {Lobe::diffuse()}, no_reuse); }), ErrorCode::kFileExists);
  no_reuse.overwrite = true;
  EXPECT_EQ(fx.run(dir, {Lobe::diffuse()}, no_reuse).reused, std::vector<bool>{false});
  // A lobe twice or none: refused.
  EXPECT_EQ(code_of([&] { fx.run(dir, {}); }), ErrorCode::kInvalidArgument);
  EXPECT_EQ(code_of([&] { fx.run(dir, {Lobe::phong(4), Lobe::phong(4)}); }), ErrorCode::kInvalidArgument);
}

// The cubic reader's files hold signed coefficients: a reused map reads back as the samples it
// was made as (no clamping of the negative coefficients beside a sharp spot), the mirror stays
// reusable (bilinear for every reader), and maps of one reader are refused for the other.
TEST(PrefilterFolder, CubicMapsReuseAsTheirSamples) {
  Fixture fx;
  // a small bright spot: its narrow lobe's spline coefficients dip below 0 around it
  for (int y = 14; y < 16; ++y)
    for (int x = 20; x < 22; ++x) fx.sky.set(x, y, Rgb(400.0f, 380.0f, 350.0f));
  fx.source.hash = map_content_hash(fx.sky);
  fx.settings.reader = Reader::kCubic;
  fx.settings.width = 64;
  const std::string dir = fresh_dir("cubic");
  const std::vector<Lobe> lobes{Lobe::phong(512), Lobe::mirror()};
  const PrefilterFolderResult first = fx.run(dir, lobes);
  EXPECT_EQ(first.made_count(), 2u);
  LoadOptions raw;
  raw.keep_negative = true;
  const EnvMap file = load_envmap(first.paths[0], raw).map;
  ASSERT_EQ(file.height(), 32 + 2 * BsplineMap::kPadRows);
  float lowest = 0;
  for (std::size_t i = 0; i < 3 * file.texel_count(); ++i) lowest = std::min(lowest, file.data()[i]);
  EXPECT_LT(lowest, 0.0f) << "the case no longer has negative coefficients";
  // the bare file says what it holds, and a plain load warns
  const LoadedMap plain = load_envmap(first.paths[0]);
  EXPECT_EQ(plain.report.layout, kBsplineLayout);
  EXPECT_TRUE(std::any_of(plain.report.warnings.begin(), plain.report.warnings.end(), [](const std::string& w) {
    return w.find("cubic B-spline coefficients") != std::string::npos;
  }));
  EXPECT_EQ(load_envmap(first.paths[1]).report.layout, "");  // the mirror: samples
  const PrefilterFolderResult again = fx.run(dir, lobes);  // no overwrite: must reuse both
  EXPECT_EQ(again.reused, (std::vector<bool>{true, true}));
  const EnvMap& made = first.maps[0].map;
  const EnvMap& back = again.maps[0].map;
  ASSERT_EQ(back.width(), made.width());
  ASSERT_EQ(back.height(), made.height());
  double worst = 0, peak = 0;
  for (int y = 0; y < made.height(); ++y) {
    for (int x = 0; x < made.width(); ++x) {
      worst = std::max(worst, std::fabs(double(luminance(back.at(x, y))) - luminance(made.at(x, y))));
      peak = std::max(peak, double(luminance(made.at(x, y))));
    }
  }
  EXPECT_LT(worst, 1e-3 * peak);
  PrefilterSettings bilinear = fx.settings;
  bilinear.reader = Reader::kBilinear;
  EXPECT_EQ(code_of([&] { prefilter_into_folder(fx.sky, lobes, bilinear, dir, fx.source, {}); }), ErrorCode::kFileExists);
}

TEST(PrefilterFolder, ACorruptManifestMeansMakeAgainNotAnError) {
  Fixture fx;
  const std::string dir = fresh_dir("corrupt");
  fx.run(dir, {Lobe::diffuse()});
  { std::ofstream(prefilter_manifest_path(dir), std::ios::trunc) << "{ not json"; }
  PrefilterFolderOptions o;
  o.overwrite = true;
  EXPECT_EQ(fx.run(dir, {Lobe::diffuse()}, o).reused, std::vector<bool>{false});
  EXPECT_NO_THROW(read_prefilter_manifest(dir));
}

}  // namespace
}  // namespace ibl

namespace ibl {
namespace {

// GGX maps are named by roughness, recorded with kind "ggx" and their roughness, read back as
// the same lobe, and reused only for that roughness (not for the Phong lobe of its peak's
// exponent, nor for another roughness).
TEST(PrefilterFolder, GgxMapsRoundTripAndReuseByRoughness) {
  Fixture fx;
  const std::string dir = fresh_dir("ggx");
  const PrefilterFolderResult first = fx.run(dir, {Lobe::ggx(0.5), Lobe::ggx(1.0)});
  EXPECT_EQ(first.made_count(), 2u);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "ggx_0.5.exr"));
  const PrefilterManifest m = read_prefilter_manifest(dir);
  ASSERT_EQ(m.maps.size(), 2u);
  EXPECT_EQ(m.maps[0].lobe.kind, Lobe::Kind::kGgx);
  EXPECT_EQ(m.maps[0].lobe.roughness, 0.5);
  const PrefilterFolderResult second =
      fx.run(dir, {Lobe::ggx(0.5), Lobe::phong(Lobe::ggx(0.5).exponent), Lobe::ggx(0.6)});
  EXPECT_EQ(second.reused, (std::vector<bool>{true, false, false}));
}

}  // namespace
}  // namespace ibl
