/* The C ABI from C: compiled as C99 with -Wall -Wextra -Wpedantic -Werror, so the header is
 * valid C99, and run, so every function links and behaves from a C caller.
 * Usage: c_api_test SCRATCH_DIR (emptied by the caller). Exit 0 when every check holds. */
#include "ibl_c.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond)                                                             \
  do {                                                                          \
    if (!(cond)) {                                                              \
      fprintf(stderr, "%s:%d: check failed: %s (last error: %s)\n", __FILE__, \
              __LINE__, #cond, ibl_last_error());                               \
      ++failures;                                                               \
    }                                                                           \
  } while (0)

/* Counts the calls; cancels once `cancel_after` calls were made (never if negative). */
typedef struct progress_state {
  int calls;
  int cancel_after;
  double last;
} progress_state;

static int on_progress(double fraction, void* user_data) {
  progress_state* s = (progress_state*)user_data;
  s->calls += 1;
  s->last = fraction;
  return s->cancel_after < 0 || s->calls < s->cancel_after;
}

static void path_join(char* out, size_t size, const char* dir, const char* name) {
  snprintf(out, size, "%s/%s", dir, name);
}

int main(int argc, char** argv) {
  char sky_path[4096], residual_path[4096], set_dir[4096];
  char hash[IBL_HASH_SIZE], map_hash[IBL_HASH_SIZE];
  ibl_envmap* sky = NULL;
  ibl_envmap* loaded = NULL;
  ibl_envmap* memory = NULL;
  ibl_envmap* residual = NULL;
  ibl_analysis* analysis = NULL;
  ibl_prefiltered_set* set = NULL;
  ibl_prefiltered_set* written = NULL;
  ibl_prefiltered_set* reused = NULL;
  char name[32];
  double exps[7];
  ibl_load_settings load;
  ibl_save_settings save;
  ibl_sun_settings sun_settings;
  ibl_prefilter_settings pre;
  ibl_write_settings write;
  ibl_catcher_settings catcher;
  ibl_envmap_info info;
  ibl_sun_info sun;
  ibl_region_info region;
  ibl_prefiltered_info pinfo;
  ibl_lobe lobes[3];
  ibl_sphere sphere;
  ibl_scene scene;
  ibl_plane plane;
  progress_state progress = {0, -1, 0.0};
  const char* text = NULL;
  size_t count = 0, i;
  float* pixels = NULL;
  float small[3];
  float ratio[6];
  double points[6] = {0, 0, 0, 40, 40, 0};
  double normal[3] = {0, 0, 1};
  double visibility[2];
  int flags[3];
  int k;

  if (argc != 2) {
    fprintf(stderr, "usage: %s SCRATCH_DIR\n", argv[0]);
    return 2;
  }
  path_join(sky_path, sizeof sky_path, argv[1], "sky.exr");
  path_join(residual_path, sizeof residual_path, argv[1], "residual.hdr");
  path_join(set_dir, sizeof set_dir, argv[1], "set");

  /* Version. */
  CHECK(ibl_version() == IBL_C_VERSION);
  CHECK((ibl_version() >> 16) == IBL_C_VERSION_MAJOR);
  {
    char expected[32];
    snprintf(expected, sizeof expected, "%d.%d.%d", IBL_C_VERSION_MAJOR, IBL_C_VERSION_MINOR,
             IBL_C_VERSION_PATCH);
    CHECK(strcmp(ibl_version_string(), expected) == 0);
  }
  CHECK(strcmp(ibl_status_name(IBL_ERROR_FILE_NOT_FOUND), "file not found") == 0);
  CHECK(strcmp(ibl_status_name(IBL_ERROR_OUT_OF_MEMORY), "out of memory") == 0);
  CHECK(strcmp(ibl_status_name(999), "unknown error") == 0);
  CHECK(ibl_last_error() != NULL);

  /* Settings defaults. */
  ibl_load_settings_init(&load);
  /* the pixel budget follows the available memory at 20 bytes a pixel, within [2^20, 2^32] */
  CHECK(load.replace_nonfinite == 0 && load.max_pixels >= ((int64_t)1 << 20) && load.max_pixels <= ((int64_t)1 << 32));
  ibl_save_settings_init(&save);
  CHECK(save.overwrite == 0 && save.half == 0);
  ibl_sun_settings_init(&sun_settings);
  CHECK(sun_settings.min_share == 0.2 && sun_settings.max_regions == 16);
  ibl_prefilter_settings_init(&pre);
  CHECK(pre.method == IBL_METHOD_AUTO && pre.tolerance == 0.005 && pre.verify == 1);
  ibl_write_settings_init(&write);
  CHECK(write.overwrite == 0 && write.source_path == NULL);
  ibl_catcher_settings_init(&catcher);
  CHECK(catcher.sun_samples == 64 && catcher.env_samples == 256 && isinf(catcher.occlusion_distance));

  /* Maps: the sky, saved and loaded back. */
  CHECK(ibl_make_sky(64, &sky) == IBL_OK && sky != NULL);
  CHECK(ibl_envmap_save(sky, sky_path, &save) == IBL_OK);
  CHECK(ibl_envmap_save(sky, sky_path, &save) == IBL_ERROR_FILE_EXISTS);
  CHECK(strstr(ibl_last_error(), "sky.exr") != NULL);
  CHECK(ibl_last_error_code() == IBL_ERROR_FILE_EXISTS);
  CHECK(ibl_load_map(sky_path, &load, &loaded) == IBL_OK && loaded != NULL);
  CHECK(ibl_envmap_get_info(loaded, &info) == IBL_OK);
  CHECK(info.width == 64 && info.height == 32 && info.convention == IBL_CONVENTION_BLENDER);
  CHECK(strcmp(info.path, sky_path) == 0 && strcmp(info.format, "openexr") == 0);
  CHECK(info.warning_count == 0);
  CHECK(ibl_envmap_warning(loaded, 0, &text) == IBL_ERROR_INVALID_ARGUMENT && text == NULL);
  pixels = (float*)malloc(sizeof(float) * 3 * 64 * 32);
  CHECK(pixels != NULL);
  if (pixels == NULL) return 1;
  CHECK(ibl_envmap_copy_pixels(loaded, small, 3) == IBL_ERROR_BUFFER_TOO_SMALL);
  CHECK(ibl_envmap_copy_pixels(loaded, pixels, 3 * 64 * 32) == IBL_OK);
  CHECK(ibl_envmap_from_pixels(64, 32, pixels, IBL_CONVENTION_BLENDER, &memory) == IBL_OK);
  CHECK(ibl_envmap_content_hash(memory, map_hash, sizeof map_hash) == IBL_OK);
  CHECK(strlen(map_hash) == 16);
  CHECK(ibl_file_content_hash(sky_path, hash, sizeof hash) == IBL_OK && strlen(hash) == 16);
  CHECK(ibl_file_content_hash(sky_path, hash, 4) == IBL_ERROR_BUFFER_TOO_SMALL);

  /* Any positive size is a map; zero is not. */
  {
    ibl_envmap* tiny = NULL;
    const float one[3] = {1, 1, 1};
    CHECK(ibl_envmap_from_pixels(1, 1, one, IBL_CONVENTION_BLENDER, &tiny) == IBL_OK);
    ibl_envmap_free(tiny);
    CHECK(ibl_envmap_from_pixels(0, 1, one, IBL_CONVENTION_BLENDER, &tiny) == IBL_ERROR_BAD_SIZE);
    CHECK(tiny == NULL);
    /* The sized entry point: a buffer shorter than the size is refused, not read past. */
    CHECK(ibl_envmap_from_pixels_checked(1, 1, one, 2, NULL, &tiny) == IBL_ERROR_BUFFER_TOO_SMALL);
    CHECK(tiny == NULL);
    CHECK(ibl_envmap_from_pixels_checked(1, 1, one, 3, &load, &tiny) == IBL_OK);
    ibl_envmap_free(tiny);
    /* A freed handle is refused by name, and a second free only records it. */
    CHECK(ibl_envmap_copy_pixels(tiny, small, 3) == IBL_ERROR_INVALID_HANDLE);
    ibl_envmap_free(tiny);
    CHECK(ibl_last_error_code() == IBL_ERROR_INVALID_HANDLE);
  }

  /* Analysis of the sky: its sun at 35 deg elevation, 60 deg azimuth. */
  CHECK(ibl_analyze(loaded, &sun_settings, on_progress, &progress, &analysis) == IBL_OK);
  CHECK(progress.calls > 0 && progress.last == 1.0);
  CHECK(ibl_analysis_get_sun(analysis, &sun) == IBL_OK);
  CHECK(sun.has_sun == 1);
  CHECK(fabs(sun.direction[2] - sin(35.0 * 3.14159265358979 / 180.0)) < 0.02);
  CHECK(sun.irradiance[0] > 10 && sun.irradiance[0] < 14);
  CHECK(sun.reason != NULL && strlen(sun.reason) > 0);
  CHECK(sun.region_count >= 1);
  CHECK(ibl_analysis_region(analysis, 0, &region) == IBL_OK && region.texels > 0);
  CHECK(ibl_analysis_region(analysis, sun.region_count, &region) == IBL_ERROR_INVALID_ARGUMENT);
  CHECK(ibl_analysis_residual(analysis, &residual) == IBL_OK && residual != NULL);
  CHECK(ibl_analysis_write_residual(analysis, residual_path, NULL) == IBL_OK);

  /* Prefilter into memory and to files. */
  lobes[0].kind = IBL_LOBE_DIFFUSE;
  lobes[0].exponent = 0;
  lobes[1].kind = IBL_LOBE_PHONG;
  lobes[1].exponent = 16;
  lobes[2].kind = IBL_LOBE_MIRROR;
  lobes[2].exponent = 0;
  lobes[0].roughness = lobes[1].roughness = lobes[2].roughness = 0;
  pre.width = 32;
  CHECK(ibl_prefilter(residual, lobes, 3, &pre, NULL, NULL, &set) == IBL_OK);
  CHECK(ibl_prefiltered_set_count(set, &count) == IBL_OK && count == 3);
  for (i = 0; i < count; ++i) {
    CHECK(ibl_prefiltered_set_info(set, i, &pinfo) == IBL_OK);
    CHECK(pinfo.width > 0 && pinfo.height > 0 && pinfo.path != NULL && pinfo.path[0] == '\0');
    CHECK(ibl_prefiltered_set_copy_pixels(set, i, pixels, 3 * 64 * 32) == IBL_OK ||
          pinfo.width * pinfo.height > 64 * 32);
  }
  CHECK(ibl_prefiltered_set_info(set, 0, &pinfo) == IBL_OK && strcmp(pinfo.name, "diffuse") == 0);
  CHECK(ibl_prefiltered_set_info(set, 1, &pinfo) == IBL_OK && strcmp(pinfo.name, "phong_16") == 0);

  write.source_path = sky_path;
  CHECK(ibl_prefilter_to_files(loaded, lobes, 3, &pre, set_dir, &write, on_progress, &progress,
                               &written) == IBL_OK);
  CHECK(ibl_prefiltered_set_info(written, 1, &pinfo) == IBL_OK && strstr(pinfo.path, "phong_16.exr") != NULL);
  CHECK(ibl_prefilter_to_files(loaded, lobes, 3, &pre, set_dir, &write, NULL, NULL, NULL) ==
        IBL_ERROR_FILE_EXISTS);
  CHECK(ibl_prefilter_reusable(set_dir, hash, lobes, 3, flags) == IBL_OK);
  CHECK(flags[0] == 1 && flags[1] == 1 && flags[2] == 1);
  CHECK(ibl_prefilter_reusable(set_dir, "0000000000000000", lobes, 3, flags) == IBL_OK);
  CHECK(flags[0] == 0 && flags[1] == 0 && flags[2] == 0);
  /* With reuse, the same call keeps every map: nothing is made, the flags say so. */
  write.reuse = 1;
  CHECK(ibl_prefilter_to_files(loaded, lobes, 3, &pre, set_dir, &write, NULL, NULL, &reused) == IBL_OK);
  for (i = 0; i < 3; ++i) {
    CHECK(ibl_prefiltered_set_info(reused, i, &pinfo) == IBL_OK && pinfo.reused == 1 && pinfo.width > 0);
  }
  ibl_prefiltered_set_free(reused);

  /* The lobes' facts, from the core. */
  CHECK(ibl_lobe_name(&lobes[1], name, sizeof name) == IBL_OK && strcmp(name, "phong_16") == 0);
  CHECK(ibl_lobe_name(&lobes[1], name, 4) == IBL_ERROR_BUFFER_TOO_SMALL);
  CHECK(ibl_default_exponents(NULL, 0, &count) == IBL_OK && count == 7);
  CHECK(ibl_default_exponents(exps, 7, &count) == IBL_OK && exps[0] == 1.0 && exps[6] == 4096.0);
  CHECK(fabs(ibl_roughness_to_exponent(0.5) - 7.5) < 1e-12);
  CHECK(fabs(ibl_exponent_to_roughness(7.5) - 0.5) < 1e-12);
  CHECK(ibl_mirror_exponent() == 8192.0);

  /* The catcher and sun visibility, a unit sphere standing on the ground at the origin. */
  sphere.center[0] = 0;
  sphere.center[1] = 0;
  sphere.center[2] = 1;
  sphere.radius = 1;
  scene.spheres = &sphere;
  scene.sphere_count = 1;
  scene.boxes = NULL;
  scene.box_count = 0;
  for (k = 0; k < 3; ++k) {
    plane.point[k] = 0;
    plane.normal[k] = k == 2 ? 1 : 0;
  }
  catcher.env_samples = 64;
  catcher.sun_samples = 16;
  CHECK(ibl_catcher_ratio(analysis, &plane, &scene, &catcher, points, 2, ratio, NULL, NULL) == IBL_OK);
  CHECK(ratio[0] < 0.9f && ratio[1] < 0.9f);                     /* under the sphere */
  CHECK(ratio[3] > 0.99f && ratio[4] > 0.99f && ratio[5] > 0.99f); /* far away */
  CHECK(ibl_sun_visibility(analysis, &scene, normal, points, 2, 16, 0, visibility) == IBL_OK);
  CHECK(visibility[1] == 1.0);

  /* Errors: NULL handles, a missing file, a cancel; out handles are cleared on failure. */
  {
    ibl_analysis* bad_analysis = analysis;
    ibl_envmap* bad_map = sky;
    CHECK(ibl_analyze(NULL, NULL, NULL, NULL, &bad_analysis) == IBL_ERROR_INVALID_ARGUMENT);
    CHECK(bad_analysis == NULL);
    CHECK(strstr(ibl_last_error(), "ibl_analyze") != NULL);
    CHECK(ibl_load_map("/nonexistent/map.exr", NULL, &bad_map) == IBL_ERROR_FILE_NOT_FOUND);
    CHECK(bad_map == NULL);
    CHECK(strstr(ibl_last_error(), "/nonexistent/map.exr") != NULL);
    progress.calls = 0;
    progress.cancel_after = 1;
    CHECK(ibl_analyze(sky, NULL, on_progress, &progress, &bad_analysis) == IBL_ERROR_CANCELLED);
    CHECK(bad_analysis == NULL && progress.calls == 1);
  }

  free(pixels);
  ibl_prefiltered_set_free(written);
  ibl_prefiltered_set_free(set);
  ibl_analysis_free(analysis);
  ibl_envmap_free(residual);
  ibl_envmap_free(memory);
  ibl_envmap_free(loaded);
  ibl_envmap_free(sky);
  ibl_envmap_free(NULL);
  ibl_analysis_free(NULL);
  ibl_prefiltered_set_free(NULL);
  if (failures == 0) printf("c_api_test: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
