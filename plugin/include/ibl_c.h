/* ibl_c.h: the C ABI of the ibl library (prefiltered image-based lighting).
 *
 * C99. The shared library libibl_c.so exports only the ibl_* functions declared here.
 * Conventions, units and the algorithms are those of the C++ core (DESIGN.md section 3):
 * world frame right-handed with Z up, directions unit vectors pointing away from the shaded
 * point (toward a light), map values radiance, Blender's equirect convention by default.
 *
 * Rules every function follows:
 * - Functions returning ibl_status return IBL_OK or an error code; they never throw, abort
 *   or print. On failure, ibl_last_error() gives a message in words (it names the file and
 *   the problem, and for a function that makes a handle, why it could not be made), and
 *   every output handle is set to NULL. The message is per thread and stays until the next
 *   failing call in the same thread.
 * - Handles are opaque and immutable once made. A handle is a token, not the address of an
 *   object: the library keeps a registry of the live handles and checks every handle passed
 *   to it, before using it, against that registry and its type (envmap, analysis, set). A
 *   pointer that is not a live handle of the type the argument takes (freed, of another type,
 *   never made by this library, garbage) is never dereferenced: the call returns
 *   IBL_ERROR_INVALID_HANDLE and ibl_last_error() names the function, the argument, the type
 *   it needed and why the pointer is not one (freed; a live handle of another type; unknown).
 *   A handle argument that is NULL is IBL_ERROR_INVALID_ARGUMENT, as any NULL pointer.
 *   Tokens are never reused, so a freed handle stays invalid even after new handles are made.
 * - Every function may be called from several threads at once, on the same handles too.
 *   ibl_*_free() may even run while another thread's call uses the handle: from then on the
 *   handle is invalid for new calls, and the object is destroyed when the running calls
 *   that use it return (strings they returned die with it).
 * - ibl_*_free(NULL) does nothing. ibl_*_free() of a pointer that is not a live handle of its
 *   type (a double free, a garbage pointer) does nothing either and records the error as a
 *   failing call would (ibl_last_error(), ibl_last_error_code() IBL_ERROR_INVALID_HANDLE).
 * - Functions taking a path to read refuse, by its type (stat(), without opening it), a path
 *   that is not a regular file: a directory, a FIFO, a device such as /dev/zero, a socket
 *   (IBL_ERROR_FILE_UNREADABLE, naming the path and what it is), so that no call blocks on a
 *   FIFO or reads forever. Functions taking a path to write refuse one that exists and is not
 *   a regular file (not a directory, for a folder) (IBL_ERROR_WRITE_FAILED). A file replaced
 *   by such a thing between that check and the open is not caught.
 * - Counts the caller sets are bounded (the limits beside each field, the CLI's where it has
 *   the option): a larger value is IBL_ERROR_INVALID_ARGUMENT, naming the field, its value and
 *   the limit, before any work; sizes over the pixel budget are refused before allocating.
 * - Strings returned through `const char**` or in info structs belong to the handle and stay
 *   valid until it is freed. Strings passed in are UTF-8 (paths as the OS takes them).
 * - A settings pointer may be NULL, meaning the defaults its *_init() function sets. Always
 *   fill settings with *_init() before changing fields, so a field added later gets its
 *   default.
 * - Buffers of pixels are float RGB, rows top-first (row 0 is the top row of the image),
 *   3 floats per texel; a capacity is counted in floats.
 */
#ifndef IBL_C_H
#define IBL_C_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#  if defined(IBL_C_BUILD)
#    define IBL_C_API __declspec(dllexport)
#  else
#    define IBL_C_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define IBL_C_API __attribute__((visibility("default")))
#else
#  define IBL_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------
 * Version. A different major version is a different ABI. Minor versions add functions, and in
 * 0.x they may also add fields at the end of settings structs (0.2: ibl_write_settings.reuse;
 * 0.4: ibl_prefilter_settings.reader), which the caller allocates: build against the header
 * of the minor version you load, and check ibl_version() (the addon requires its minor). */

#define IBL_C_VERSION_MAJOR 0
#define IBL_C_VERSION_MINOR 5
#define IBL_C_VERSION_PATCH 0
/* The value ibl_version() returns for these numbers. */
#define IBL_C_VERSION_PACK(major, minor, patch) \
  (((unsigned)(major) << 16) | ((unsigned)(minor) << 8) | (unsigned)(patch))
#define IBL_C_VERSION \
  IBL_C_VERSION_PACK(IBL_C_VERSION_MAJOR, IBL_C_VERSION_MINOR, IBL_C_VERSION_PATCH)

/* The library's version as (major << 16) | (minor << 8) | patch, and as "major.minor.patch".
 * Compare ibl_version() >> 16 with IBL_C_VERSION_MAJOR before using anything else. */
IBL_C_API unsigned ibl_version(void);
IBL_C_API const char* ibl_version_string(void);

/* ---------------------------------------------------------------------------------------
 * Errors. The values 0 to 12 are those of the core's ibl::ErrorCode; 13 and up are the C
 * ABI's own. */

typedef enum ibl_status {
  IBL_OK = 0,
  IBL_ERROR_INVALID_ARGUMENT = 1, /* a parameter out of range, or a NULL handle or pointer */
  IBL_ERROR_FILE_NOT_FOUND = 2,
  IBL_ERROR_FILE_UNREADABLE = 3,  /* exists but cannot be opened or read */
  IBL_ERROR_NOT_AN_IMAGE = 4,
  IBL_ERROR_TRUNCATED = 5,        /* truncated or corrupt content */
  IBL_ERROR_BAD_SIZE = 6,         /* zero or negative dimensions */
  IBL_ERROR_TOO_LARGE = 7,        /* over the pixel budget; refused before allocating */
  IBL_ERROR_NON_FINITE = 8,       /* NaN or Inf pixels, and not asked to replace them */
  IBL_ERROR_WRITE_FAILED = 9,
  IBL_ERROR_FILE_EXISTS = 10,     /* refusing to replace an existing file */
  IBL_ERROR_CANCELLED = 11,       /* the progress callback returned 0 */
  IBL_ERROR_INTERNAL = 12,        /* a bug: please report the message */
  IBL_ERROR_OUT_OF_MEMORY = 13,   /* an allocation failed (C ABI only) */
  IBL_ERROR_BUFFER_TOO_SMALL = 14, /* a caller's buffer is smaller than the call needs (C ABI
                                      only): it cannot hold the result, or holds fewer
                                      floats than the size given says (since 0.3) */
  IBL_ERROR_INVALID_HANDLE = 15   /* a handle argument is not a live handle of its type: freed,
                                     of another type, or never made by the library (C ABI
                                     only; since 0.3) */
} ibl_status;

/* The message of the last failing call in this thread ("" if none yet). Never NULL. */
IBL_C_API const char* ibl_last_error(void);
/* The code of the last failing call in this thread (IBL_OK if none yet). */
IBL_C_API ibl_status ibl_last_error_code(void);
/* A short name for a code: "invalid argument", "file not found", ...; "unknown error" for
 * other values. Never NULL. */
IBL_C_API const char* ibl_status_name(int status);

/* ---------------------------------------------------------------------------------------
 * Progress. Long calls take an ibl_progress_fn (may be NULL) and a user pointer passed back
 * to it. It gets the fraction done in [0, 1]; returning 0 cancels: the call stops at its
 * next check and returns IBL_ERROR_CANCELLED. It may be called from a worker thread, never
 * from two threads at once, and must not call back into the library. */

typedef int (*ibl_progress_fn)(double fraction, void* user_data);

/* ---------------------------------------------------------------------------------------
 * Handles. */

typedef struct ibl_envmap ibl_envmap;                   /* an environment map (radiance) */
typedef struct ibl_analysis ibl_analysis;               /* sun + residual of a map */
typedef struct ibl_prefiltered_set ibl_prefiltered_set; /* prefiltered maps of one map */

/* ---------------------------------------------------------------------------------------
 * Environment maps. */

typedef enum ibl_convention {
  IBL_CONVENTION_BLENDER = 0, /* u = 0.5 - atan2(y, x) / 2pi, v = 0.5 + asin(z) / pi */
  IBL_CONVENTION_POVRAY = 1,  /* POV-Ray's map_type 1 */
  IBL_CONVENTION_GLSL = 2     /* the seed's Fragmentarium mapping */
} ibl_convention;

typedef struct ibl_load_settings {
  int replace_nonfinite; /* nonzero: NaN/Inf pixels become 0 (counted) instead of an error */
  int64_t max_pixels;    /* refuse larger images before allocating (default: what the memory
                            available at ibl_load_settings_init() holds at 20 bytes a pixel) */
  int convention;        /* ibl_convention of the file (default IBL_CONVENTION_BLENDER) */
} ibl_load_settings;
IBL_C_API void ibl_load_settings_init(ibl_load_settings* settings);

/* Loads an .hdr, .exr or LDR image. IBL_ERROR_FILE_NOT_FOUND, _FILE_UNREADABLE (also for a
 * directory, FIFO or device), _NOT_AN_IMAGE, _TRUNCATED, _BAD_SIZE, _TOO_LARGE or
 * _NON_FINITE with a message naming the file. Negative values are clamped to 0 and counted;
 * an aspect other than 2:1 is a warning (ibl_envmap_warning).
 * A PNG file (by its signature, whatever its name) is checked before it is decoded and one
 * that libpng would fail on (corrupt or truncated image data, a bad CRC on a critical chunk,
 * an invalid header, ...) is refused with _NOT_AN_IMAGE or _TRUNCATED: OpenImageIO's PNG
 * reader lets libpng print such errors to stderr, which this library must not do. */
IBL_C_API ibl_status ibl_load_map(const char* path, const ibl_load_settings* settings,
                                  ibl_envmap** out_map);
/* The built-in sky (width x width/2, sun at 35 deg elevation, 60 deg azimuth, half-angle
 * 1.5 deg, E_sun = (12, 10.5, 8.5)); 2 <= width <= 32768 (`ibl sky --width`). */
IBL_C_API ibl_status ibl_make_sky(int width, ibl_envmap** out_map);
/* A map from the caller's pixels (copied): width * height * 3 floats, rows top-first,
 * `float_count` the number of floats `rgb` holds (IBL_ERROR_BUFFER_TOO_SMALL if fewer than
 * width * height * 3; only those are read). The pixels go through the file loader's rules,
 * so a map made here and one loaded from a file of the same pixels are the same map with the
 * same counts and warnings: `settings` (NULL: the defaults) gives the convention, the pixel
 * budget (IBL_ERROR_TOO_LARGE before allocating) and replace_nonfinite (NaN/Inf are
 * IBL_ERROR_NON_FINITE, or 0 and counted); negative values are clamped to 0 and counted; an
 * aspect other than 2:1 is a warning. ibl_envmap_info.path and .format are "memory".
 * Since 0.3. */
IBL_C_API ibl_status ibl_envmap_from_pixels_checked(int width, int height, const float* rgb,
                                                    size_t float_count,
                                                    const ibl_load_settings* settings,
                                                    ibl_envmap** out_map);
/* As ibl_envmap_from_pixels_checked with the default load settings and this convention, but
 * without the buffer's size: `rgb` must hold width * height * 3 floats, which this function
 * cannot check (a shorter buffer is read past its end). Prefer the checked function. Since
 * 0.3 it clamps negative values to 0 (counted) as the file loader does; before, it kept them. */
IBL_C_API ibl_status ibl_envmap_from_pixels(int width, int height, const float* rgb,
                                            int convention, ibl_envmap** out_map);
IBL_C_API void ibl_envmap_free(ibl_envmap* map);

typedef struct ibl_envmap_info {
  int width;
  int height;
  int convention;           /* ibl_convention */
  int source_channels;      /* of the file: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA */
  int srgb_decoded;         /* an LDR file decoded from sRGB */
  int64_t nonfinite_count;  /* NaN/Inf values replaced by 0 */
  int64_t negative_count;   /* negative values clamped to 0 */
  size_t warning_count;
  const char* path;         /* the file, "builtin:sky" or "memory" */
  const char* format;       /* OpenImageIO's format name, "builtin" or "memory" */
  const char* pixel_type;   /* of the file: "half", "float", "uint8", ... */
} ibl_envmap_info;
IBL_C_API ibl_status ibl_envmap_get_info(const ibl_envmap* map, ibl_envmap_info* out_info);
IBL_C_API ibl_status ibl_envmap_warning(const ibl_envmap* map, size_t index,
                                        const char** out_text);
/* Copies the pixels: capacity >= width * height * 3, else IBL_ERROR_BUFFER_TOO_SMALL. */
IBL_C_API ibl_status ibl_envmap_copy_pixels(const ibl_envmap* map, float* rgb,
                                            size_t capacity);

typedef struct ibl_save_settings {
  int overwrite; /* nonzero: replace an existing file (otherwise IBL_ERROR_FILE_EXISTS) */
  int half;      /* nonzero: half-float EXR (refused for values above 65504) */
} ibl_save_settings;
IBL_C_API void ibl_save_settings_init(ibl_save_settings* settings);

/* Writes .exr or .hdr (by the extension), atomically (a temporary file, then a rename). A
 * path that exists and is not a regular file is refused (IBL_ERROR_WRITE_FAILED). */
IBL_C_API ibl_status ibl_envmap_save(const ibl_envmap* map, const char* path,
                                     const ibl_save_settings* settings);

/* The 64-bit FNV-1a hash of a file's bytes as 16 hex digits and a NUL: the manifest's
 * "hash_fnv1a64". `out` holds at least IBL_HASH_SIZE chars. Only a regular file is hashed:
 * a directory, FIFO or device (/dev/zero) is IBL_ERROR_FILE_UNREADABLE at once. */
#define IBL_HASH_SIZE 17
IBL_C_API ibl_status ibl_file_content_hash(const char* path, char* out, size_t size);
/* The same hash over a map's size, convention and pixels. */
IBL_C_API ibl_status ibl_envmap_content_hash(const ibl_envmap* map, char* out, size_t size);

/* ---------------------------------------------------------------------------------------
 * Analysis: the dominant light (sun) and the map without it (the residual). */

typedef struct ibl_sun_settings {
  double seed_contrast;     /* a region needs a texel above this x its background (64) */
  double grow_contrast;     /* and holds the connected texels above this x background (8) */
  double background_radius; /* radians: the cap of the background median (30 deg) */
  int rim_texels;           /* layers added around the bright texels (1) */
  int ring_texels;          /* layers of the ring the fill is estimated from (3) */
  int max_regions;          /* regions measured in full (16; at most 65536) */
  double min_share;         /* decision: least share of the irradiance at its normal (0.2) */
  double max_half_angle;    /* decision: radians, largest half-angle and spread (15 deg) */
} ibl_sun_settings;
IBL_C_API void ibl_sun_settings_init(ibl_sun_settings* settings);

/* Cancellable. IBL_ERROR_NON_FINITE for NaN/Inf texels. */
IBL_C_API ibl_status ibl_analyze(const ibl_envmap* map, const ibl_sun_settings* settings,
                                 ibl_progress_fn progress, void* user_data,
                                 ibl_analysis** out_analysis);
IBL_C_API void ibl_analysis_free(ibl_analysis* analysis);

typedef struct ibl_sun_info {
  int has_sun;               /* the decision: a dominant compact light was found */
  double direction[3];       /* unit, toward the sun, world frame (Z up) */
  double half_angle;         /* radians */
  double extent;             /* 1 - cos(half_angle) */
  double irradiance[3];      /* E_sun: RGB irradiance at normal incidence, W/m^2 */
  double share;              /* of the irradiance at the sun's normal that the sun gives */
  double spread_half_angle;  /* radians: energy-weighted angular radius of the region */
  double input_power[3];     /* integral of L dw of the input, per channel */
  double residual_power[3];  /* the same of the residual: input - E_sun */
  int regions_found;         /* bright regions found (before the max_regions cut) */
  size_t region_count;       /* regions measured (ibl_analysis_region) */
  const char* reason;        /* the decision in words, with its numbers */
} ibl_sun_info;
/* With has_sun 0, the light fields are 0 (direction (0, 0, 1)). */
IBL_C_API ibl_status ibl_analysis_get_sun(const ibl_analysis* analysis, ibl_sun_info* out);

typedef struct ibl_region_info {
  double direction[3];
  double half_angle;
  double extent;
  double irradiance[3];
  double share;
  double spread_half_angle;
  double solid_angle;
  double peak_luminance;
  double peak_contrast;
  int texels;
  int peak_x;
  int peak_y;
} ibl_region_info;
/* Region `index` (by decreasing luminance of E) of ibl_sun_info.region_count. */
IBL_C_API ibl_status ibl_analysis_region(const ibl_analysis* analysis, size_t index,
                                         ibl_region_info* out);
/* A new map holding the residual (the input with the sun replaced by its fill). */
IBL_C_API ibl_status ibl_analysis_residual(const ibl_analysis* analysis, ibl_envmap** out_map);
/* Writes the residual as ibl_envmap_save does. */
IBL_C_API ibl_status ibl_analysis_write_residual(const ibl_analysis* analysis, const char* path,
                                                 const ibl_save_settings* settings);

/* ---------------------------------------------------------------------------------------
 * Prefiltering. */

typedef enum ibl_lobe_kind {
  IBL_LOBE_DIFFUSE = 0, /* max(0, n.w) / pi: the map stores E / pi */
  IBL_LOBE_PHONG = 1,   /* (n + 1) / 2pi max(0, r.w)^n around the reflection vector */
  IBL_LOBE_MIRROR = 2,  /* the map itself */
  IBL_LOBE_GGX = 3      /* the split sum's GGX lobe D(h) (r.w) / 4N with n = v = r (Karis 2013;
                           docs/ggx.md), for the Principled BSDF's roughness (since 0.5) */
} ibl_lobe_kind;

typedef struct ibl_lobe {
  int kind;         /* ibl_lobe_kind */
  double exponent;  /* Phong n >= 0; ignored for diffuse and mirror; for GGX, set on output
                       to the Phong exponent of its peak's curvature, 1 / r^4, and ignored
                       on input */
  double roughness; /* GGX: the Principled roughness r in [0.02, 1], alpha = r^2 (since 0.5) */
} ibl_lobe;

typedef enum ibl_method {
  IBL_METHOD_AUTO = 0,    /* the cheapest method and size that meet the tolerance */
  IBL_METHOD_EXACT = 1,   /* the texel sum: the reference */
  IBL_METHOD_PYRAMID = 2, /* a coarser level + the bright spots summed exactly */
  IBL_METHOD_SH = 3,      /* spherical harmonics of the spot-free map + the spots */
  IBL_METHOD_SAMPLED = 4  /* Monte Carlo with MIS */
} ibl_method;

typedef enum ibl_reader {
  IBL_READER_BILINEAR = 0, /* the samples, read linearly (Environment Texture, POV-Ray) */
  IBL_READER_CUBIC = 1     /* files hold cubic B-spline coefficients, width x (height + 4),
                              for Blender's "Cubic" interpolation (ibl/bspline_map.h) */
} ibl_reader;

typedef struct ibl_prefilter_settings {
  int method;         /* ibl_method (auto) */
  double tolerance;   /* largest error read back by `reader`, / peak (0.005) */
  int width;          /* output width, height = width / 2; 0 = from the tolerance (0);
                         at most 65536 (`ibl prefilter --width`) */
  int max_width;      /* cap of automatic widths (4096; at most 65536) */
  int samples;        /* sampled: samples per texel (256; at most 2^20, `--samples`) */
  uint32_t seed;      /* sampled (1) */
  int verify;         /* nonzero: measure the error against the exact sum at probes (1) */
  int probes;         /* probe directions of the check (256; at most 100000, `--probes`) */
  int reader;         /* ibl_reader the maps are made, checked and written for (bilinear;
                         since 0.4; cubic needs an even width) */
} ibl_prefilter_settings;
IBL_C_API void ibl_prefilter_settings_init(ibl_prefilter_settings* settings);

/* Prefilters `map` for every lobe (1 to 1024 lobes), sharing the work between them.
 * Cancellable. */
IBL_C_API ibl_status ibl_prefilter(const ibl_envmap* map, const ibl_lobe* lobes,
                                   size_t lobe_count, const ibl_prefilter_settings* settings,
                                   ibl_progress_fn progress, void* user_data,
                                   ibl_prefiltered_set** out_set);
IBL_C_API void ibl_prefiltered_set_free(ibl_prefiltered_set* set);

typedef struct ibl_prefiltered_info {
  ibl_lobe lobe;
  const char* name;      /* Lobe::name(): "diffuse", "phong_64", "mirror": the file stem */
  const char* method;    /* the method that made it: "exact", "pyramid", "sh", "sampled" */
  const char* detail;
  const char* path;      /* the file it was written to, "" if not written */
  int width;
  int height;
  int verified;          /* the measured fields hold numbers */
  int probes;
  double peak;           /* largest luminance of the map */
  double expected_error; /* predicted max error / peak */
  double measured_mean;  /* mean |luminance error| / peak at the probes */
  double measured_max;   /* max |luminance error| / peak at the probes */
  double seconds;        /* time to make it, without the check */
  int reused;            /* ibl_prefilter_to_files: 1 if the map was already in the folder */
} ibl_prefiltered_info;
IBL_C_API ibl_status ibl_prefiltered_set_count(const ibl_prefiltered_set* set, size_t* out_count);
IBL_C_API ibl_status ibl_prefiltered_set_info(const ibl_prefiltered_set* set, size_t index,
                                              ibl_prefiltered_info* out_info);
/* Copies map `index` into the caller's buffer: capacity >= width * height * 3. */
IBL_C_API ibl_status ibl_prefiltered_set_copy_pixels(const ibl_prefiltered_set* set,
                                                     size_t index, float* rgb, size_t capacity);

typedef struct ibl_write_settings {
  int overwrite;           /* nonzero: replace existing maps and manifest */
  int half;                /* nonzero: half-float EXR maps */
  const char* source_path; /* the input named in the manifest, and hashed if it is a file;
                              NULL: the map's own file (or its pixels if not from a file) */
  int reuse;               /* nonzero: keep the maps already in `dir` that were made from this
                              input (same content hash) at this tolerance or tighter */
} ibl_write_settings;
IBL_C_API void ibl_write_settings_init(ibl_write_settings* settings);

/* Prefilters and writes the set to `dir` as `ibl prefilter` does: one float EXR per lobe
 * named by the lobe (diffuse.exr, phong_64.exr, mirror.exr) and manifest.json, in the same
 * format (the core's prefilter_into_folder(), as `ibl prefilter` and `ibl render --maps`).
 * With reuse, the maps already in `dir` that were made from this input are kept and the
 * manifest lists old and new. Refuses (IBL_ERROR_FILE_EXISTS) before any work if a map to be
 * made would replace a file and overwrite is 0; every map is computed before any file is
 * written, and the manifest is written last, atomically. out_set may be NULL; otherwise it
 * gets the set (a reused map read back from its file), with the paths and `reused` flags.
 * `dir` must be a folder or not exist yet, and the file to hash (source_path, or the map's
 * own file) a regular file. */
IBL_C_API ibl_status ibl_prefilter_to_files(const ibl_envmap* map, const ibl_lobe* lobes,
                                            size_t lobe_count,
                                            const ibl_prefilter_settings* settings,
                                            const char* dir,
                                            const ibl_write_settings* write_settings,
                                            ibl_progress_fn progress, void* user_data,
                                            ibl_prefiltered_set** out_set);
/* For each lobe, out_flags[i] = 1 if dir/manifest.json was made from an input with this
 * content hash, lists the lobe for the bilinear reader and its file exists; else 0. A
 * missing or corrupt manifest gives all 0 (not an error). */
IBL_C_API ibl_status ibl_prefilter_reusable(const char* dir, const char* source_hash,
                                            const ibl_lobe* lobes, size_t lobe_count,
                                            int* out_flags);

/* The lobes' facts, defined once in the core (lobe.h), so that callers never restate them.
 * ibl_lobe_name: the lobe's name and map file stem ("diffuse", "phong_64", "phong_6.35",
 * "mirror") into out; IBL_ERROR_BUFFER_TOO_SMALL if size cannot hold it (32 always can). */
IBL_C_API ibl_status ibl_lobe_name(const ibl_lobe* lobe, char* out, size_t size);
/* The default Phong exponents (1, 4, 16, ..., 4096): *out_count gets how many there are and
 * out (may be NULL when capacity is 0) the first min(capacity, count) of them. */
IBL_C_API ibl_status ibl_default_exponents(double* out, size_t capacity, size_t* out_count);

/* The split sum's second factor (ibl/dfg.h): the GGX directional-albedo table of
 * `ibl dfg`, size x size (2 to 1024), written to `path` (.exr, float: R = scale A, G = bias
 * B of F0, B = the average albedo E_avg; columns n.v and rows roughness at (i + 0.5) / size,
 * row 0 the smoothest, at the top of the file). Refuses (IBL_ERROR_FILE_EXISTS) to replace
 * a file unless overwrite is nonzero. out_error (may be NULL) gets the quadrature's stated
 * error. Since 0.5. */
IBL_C_API ibl_status ibl_dfg_write(const char* path, int size, int overwrite, double* out_error);
/* Principled roughness -> reflection-vector Phong exponent, n = (1 / r^4 - 1) / 2 (+inf at
 * r = 0, 0 at r >= 1), and back, r = (1 / (2n + 1))^(1/4); lobe.h gives the derivation. */
IBL_C_API double ibl_roughness_to_exponent(double roughness);
IBL_C_API double ibl_exponent_to_roughness(double exponent);
/* Exponents above this are mirrors (8192). */
IBL_C_API double ibl_mirror_exponent(void);

/* ---------------------------------------------------------------------------------------
 * Sun shadows and the shadow-catcher ground plane, over a scene of spheres and boxes. */

typedef struct ibl_sphere {
  double center[3];
  double radius;
} ibl_sphere;

typedef struct ibl_box {
  double lo[3]; /* axis-aligned, lo <= hi on every axis */
  double hi[3];
} ibl_box;

typedef struct ibl_scene {
  const ibl_sphere* spheres;
  size_t sphere_count;
  const ibl_box* boxes;
  size_t box_count;
} ibl_scene;

typedef struct ibl_plane {
  double point[3];  /* any point of the plane */
  double normal[3]; /* the side objects stand on; normalised on use */
} ibl_plane;

typedef struct ibl_catcher_settings {
  int sun_samples;           /* cone samples per point for the sun (64; at most 65536) */
  int env_samples;           /* samples per point of each environment strategy (256; at most
                                65536, as `ibl render --samples`) */
  double occlusion_distance; /* environment rays longer than this are unoccluded (+inf) */
  uint32_t seed;             /* (0) */
} ibl_catcher_settings;
IBL_C_API void ibl_catcher_settings_init(ibl_catcher_settings* settings);

/* The shadow-catcher ratio E_with_objects / E_without (per RGB channel, 1 where nothing
 * occludes) at `point_count` points (3 doubles each, projected onto the plane), lit by the
 * analysis' sun (none if has_sun is 0) and residual map. out_rgb holds 3 floats per point.
 * scene may be NULL (nothing occludes). Parallel, deterministic, cancellable. At most
 * 16384 * 8192 points (the default pixel budget of a map). */
IBL_C_API ibl_status ibl_catcher_ratio(const ibl_analysis* analysis, const ibl_plane* plane,
                                       const ibl_scene* scene,
                                       const ibl_catcher_settings* settings,
                                       const double* points, size_t point_count,
                                       float* out_rgb, ibl_progress_fn progress,
                                       void* user_data);

/* The cosine-weighted visible fraction of the analysis' sun disk at each point (3 doubles)
 * on a surface of normal `normal` (3 doubles): out[i] in [0, 1], 1 with no sun or nothing in
 * the way. `samples` cone samples per point (1 to 65536); at most 16384 * 8192 points. */
IBL_C_API ibl_status ibl_sun_visibility(const ibl_analysis* analysis, const ibl_scene* scene,
                                        const double* normal, const double* points,
                                        size_t point_count, int samples, uint32_t seed,
                                        double* out_visibility);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* IBL_C_H */
