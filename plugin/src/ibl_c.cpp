// The C ABI (ibl_c.h) over the C++ core. The only file that implements it.
//
// Every entry point runs its body inside guarded(): an ibl::Error becomes its own code, a
// std::bad_alloc IBL_ERROR_OUT_OF_MEMORY and anything else IBL_ERROR_INTERNAL, with the
// message kept per thread for ibl_last_error(). No exception crosses into C, where it would
// terminate the host (Blender) or be undefined behaviour.
//
// A handle given to C is not the address of its object but a token that the handle registry
// (below) maps to it. A pointer the caller passes in is therefore only ever compared, never
// dereferenced: a freed, foreign or garbage "handle" is an error, not a crash in the host.
#include "ibl_c.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "ibl/content_hash.h"
#include "ibl/dfg.h"
#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/memory_budget.h"
#include "ibl/occlusion.h"
#include "ibl/prefilter.h"
#include "ibl/prefilter_set.h"
#include "ibl/shadow_catcher.h"
#include "ibl/sky.h"
#include "ibl/sun.h"

// The C codes are the core's codes where both have one: a message and its code then mean
// the same thing on both sides of the boundary.
static_assert(IBL_OK == static_cast<int>(ibl::ErrorCode::kOk), "codes must match");
static_assert(IBL_ERROR_INVALID_ARGUMENT == static_cast<int>(ibl::ErrorCode::kInvalidArgument), "");
static_assert(IBL_ERROR_FILE_NOT_FOUND == static_cast<int>(ibl::ErrorCode::kFileNotFound), "");
static_assert(IBL_ERROR_FILE_UNREADABLE == static_cast<int>(ibl::ErrorCode::kFileUnreadable), "");
static_assert(IBL_ERROR_NOT_AN_IMAGE == static_cast<int>(ibl::ErrorCode::kNotAnImage), "");
static_assert(IBL_ERROR_TRUNCATED == static_cast<int>(ibl::ErrorCode::kTruncated), "");
static_assert(IBL_ERROR_BAD_SIZE == static_cast<int>(ibl::ErrorCode::kBadSize), "");
static_assert(IBL_ERROR_TOO_LARGE == static_cast<int>(ibl::ErrorCode::kTooLarge), "");
static_assert(IBL_ERROR_NON_FINITE == static_cast<int>(ibl::ErrorCode::kNonFinite), "");
static_assert(IBL_ERROR_WRITE_FAILED == static_cast<int>(ibl::ErrorCode::kWriteFailed), "");
static_assert(IBL_ERROR_FILE_EXISTS == static_cast<int>(ibl::ErrorCode::kFileExists), "");
static_assert(IBL_ERROR_CANCELLED == static_cast<int>(ibl::ErrorCode::kCancelled), "");
static_assert(IBL_ERROR_INTERNAL == static_cast<int>(ibl::ErrorCode::kInternal), "");
static_assert(IBL_CONVENTION_BLENDER == static_cast<int>(ibl::Convention::kBlender), "");
static_assert(IBL_CONVENTION_POVRAY == static_cast<int>(ibl::Convention::kPovRay), "");
static_assert(IBL_CONVENTION_GLSL == static_cast<int>(ibl::Convention::kGlsl), "");
static_assert(IBL_LOBE_DIFFUSE == static_cast<int>(ibl::Lobe::Kind::kDiffuse), "");
static_assert(IBL_LOBE_PHONG == static_cast<int>(ibl::Lobe::Kind::kPhong), "");
static_assert(IBL_LOBE_MIRROR == static_cast<int>(ibl::Lobe::Kind::kMirror), "");
static_assert(IBL_LOBE_GGX == static_cast<int>(ibl::Lobe::Kind::kGgx), "");
static_assert(IBL_METHOD_AUTO == static_cast<int>(ibl::Method::kAuto), "");
static_assert(IBL_METHOD_EXACT == static_cast<int>(ibl::Method::kExact), "");
static_assert(IBL_METHOD_PYRAMID == static_cast<int>(ibl::Method::kPyramid), "");
static_assert(IBL_METHOD_SH == static_cast<int>(ibl::Method::kSh), "");
static_assert(IBL_METHOD_SAMPLED == static_cast<int>(ibl::Method::kSampled), "");

// The objects behind the handles: plain structs holding core values, immutable once
// registered. The C structs ibl_envmap, ... stay incomplete here on purpose, so that no
// code can dereference a caller's pointer by mistake.
namespace {

struct EnvmapObject {
  ibl::EnvMap map;
  ibl::LoadReport report;  // for a file; filled in by hand for the sky and memory maps
  bool from_file = false;
};

struct AnalysisObject {
  ibl::SunAnalysis analysis;
};

struct SetObject {
  std::vector<ibl::PrefilteredMap> maps;
  // Kept beside the maps so the const char* in ibl_prefiltered_info stay valid.
  std::vector<std::string> names;
  std::vector<std::string> paths;  // "" until written
  std::vector<bool> reused;        // per map, from ibl_prefilter_to_files (empty otherwise)
};

}  // namespace

namespace {

using ibl::Error;
using ibl::ErrorCode;

// The last failure of this thread. A failure to store the message (out of memory) falls
// back to a fixed text rather than throwing out of the error path.
thread_local std::string t_message;
thread_local const char* t_fallback = nullptr;
thread_local ibl_status t_code = IBL_OK;

ibl_status fail(ibl_status code, const char* message) noexcept {
  t_code = code;
  try {
    t_message = message;
    t_fallback = nullptr;
  } catch (...) {
    t_fallback = "out of memory while storing the error message";
  }
  return code;
}

template <class F>
ibl_status guarded(F&& body) noexcept {
  try {
    body();
    return IBL_OK;
  } catch (const Error& e) {
    return fail(static_cast<ibl_status>(e.code()), e.what());
  } catch (const std::bad_alloc&) {
    return fail(IBL_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    try {
      const std::string m = std::string("internal error: ") + e.what();
      return fail(IBL_ERROR_INTERNAL, m.c_str());
    } catch (...) {
      return fail(IBL_ERROR_INTERNAL, "internal error");
    }
  } catch (...) {
    return fail(IBL_ERROR_INTERNAL, "internal error: an unknown exception");
  }
}

[[noreturn]] void invalid(const std::string& message) {
  throw Error(ErrorCode::kInvalidArgument, message);
}

// NULL checks with the function and parameter named, so the message says which call erred.
template <class T>
void require(const T* p, const char* function, const char* what) {
  if (p == nullptr) invalid(std::string(function) + ": " + what + " is NULL");
}

template <class T>
void clear_out(T** out) {
  if (out != nullptr) *out = nullptr;
}

// ---------------------------------------------------------------------------------------
// The handle registry. Every live handle is a token mapped to a shared_ptr of its object and
// the object's kind, under one mutex. A call looks the token up and holds its own reference
// for as long as it runs, so ibl_*_free() in another thread can never pull an object from
// under a running call: the token dies at once, the object when the last call using it
// returns. Tokens are never reused, so a stale handle can never alias a newer object (as a
// reused heap address would): kBase + 4 * serial + kind, with a 64-bit serial.

constexpr ibl_status kInvalidHandle = IBL_ERROR_INVALID_HANDLE;

enum class Kind : std::uintptr_t { kEnvmap = 1, kAnalysis = 2, kSet = 3 };

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kEnvmap: return "ibl_envmap";
    case Kind::kAnalysis: return "ibl_analysis";
    case Kind::kSet: return "ibl_prefiltered_set";
  }
  return "unknown";
}

template <class T>
struct KindOf;
template <>
struct KindOf<EnvmapObject> {
  static constexpr Kind kind = Kind::kEnvmap;
  using Handle = ibl_envmap;
};
template <>
struct KindOf<AnalysisObject> {
  static constexpr Kind kind = Kind::kAnalysis;
  using Handle = ibl_analysis;
};
template <>
struct KindOf<SetObject> {
  static constexpr Kind kind = Kind::kSet;
  using Handle = ibl_prefiltered_set;
};

class Registry {
 public:
  // Far below where Linux places heap, mmap and stack on 64-bit targets, so that a real
  // pointer passed by mistake is unlikely to equal a token (it would still never be
  // dereferenced: at worst it names another live handle of the caller's own).
  static constexpr std::uintptr_t kBase =
      sizeof(std::uintptr_t) >= 8 ? static_cast<std::uintptr_t>(0x1b1ULL << 36) : 0x1b100000u;
  static constexpr std::uintptr_t kMaxSerial = (std::numeric_limits<std::uintptr_t>::max() - kBase) / 4 - 1;

  std::uintptr_t add(Kind kind, std::shared_ptr<const void> object) {
    const std::lock_guard<std::mutex> lock(mutex_);
    // Only reachable on 32-bit targets after about a billion handles: refuse rather than
    // wrap around to tokens that were handed out before.
    if (next_serial_ > kMaxSerial) throw Error(ErrorCode::kInternal, "the library ran out of handle numbers");
    const std::uintptr_t token = kBase + 4 * next_serial_ + static_cast<std::uintptr_t>(kind);
    live_.emplace(token, Entry{kind, std::move(object)});  // may throw bad_alloc: nothing changed yet
    ++next_serial_;
    return token;
  }

  // The object of a live token of this kind; otherwise nullptr and *why says why not.
  std::shared_ptr<const void> find(std::uintptr_t token, Kind kind, std::string* why) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = live_.find(token);
    if (it != live_.end() && it->second.kind == kind) return it->second.object;
    *why = why_not(token, it != live_.end() ? &it->second : nullptr);
    return nullptr;
  }

  // As find(), and the token is dead from now on. The caller drops the returned reference
  // outside the lock, so a large map is never destroyed while other calls wait.
  std::shared_ptr<const void> remove(std::uintptr_t token, Kind kind, std::string* why) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = live_.find(token);
    if (it != live_.end() && it->second.kind == kind) {
      std::shared_ptr<const void> object = std::move(it->second.object);
      live_.erase(it);
      return object;
    }
    *why = why_not(token, it != live_.end() ? &it->second : nullptr);
    return nullptr;
  }

 private:
  struct Entry {
    Kind kind;
    std::shared_ptr<const void> object;
  };

  // Under the lock. The token layout tells a freed handle (of which kind) from a pointer
  // the library never made.
  std::string why_not(std::uintptr_t token, const Entry* live_other) const {
    if (live_other != nullptr) return std::string("it is a live ") + kind_name(live_other->kind) + " handle";
    if (token >= kBase) {
      const std::uintptr_t offset = token - kBase;
      const std::uintptr_t serial = offset / 4;
      const std::uintptr_t kind = offset % 4;
      if (serial >= 1 && serial < next_serial_ && kind >= 1 && kind <= 3) {
        return std::string("it was an ") + kind_name(static_cast<Kind>(kind)) +
               " handle and has been freed";
      }
    }
    return "the library never made it (a garbage or foreign pointer)";
  }

  std::mutex mutex_;
  std::unordered_map<std::uintptr_t, Entry> live_;
  std::uintptr_t next_serial_ = 1;
};

// Never destroyed: a host may free handles from its own exit handlers, after this file's
// statics would have been destroyed. Still reachable from here, so not a leak to LSan.
Registry& registry() {
  static Registry* const r = new Registry;
  return *r;
}

std::uintptr_t token_of(const void* handle) { return reinterpret_cast<std::uintptr_t>(handle); }

std::string not_live(const char* function, const char* what, Kind kind, const std::string& why) {
  return std::string(function) + ": " + what + " is not a live " + kind_name(kind) + " handle: " + why;
}

// The object behind a handle argument, held for the rest of the call. NULL stays
// IBL_ERROR_INVALID_ARGUMENT (as before); anything else that is not a live handle of the
// right kind is IBL_ERROR_INVALID_HANDLE, naming the function, the argument and the kind.
template <class T>
std::shared_ptr<const T> live(const typename KindOf<T>::Handle* handle, const char* function,
                              const char* what) {
  require(handle, function, what);
  std::string why;
  std::shared_ptr<const void> object = registry().find(token_of(handle), KindOf<T>::kind, &why);
  if (!object) throw Error(static_cast<ErrorCode>(kInvalidHandle), not_live(function, what, KindOf<T>::kind, why));
  return std::static_pointer_cast<const T>(std::move(object));
}

// Registers a finished object and returns its handle: the last step of a call that makes
// one, so a failure before it leaves nothing registered.
template <class T>
typename KindOf<T>::Handle* publish(std::shared_ptr<const T> object) {
  return reinterpret_cast<typename KindOf<T>::Handle*>(
      registry().add(KindOf<T>::kind, std::static_pointer_cast<const void>(std::move(object))));
}

// ibl_*_free(): NULL does nothing; a dead or unknown pointer does nothing but record the
// error for ibl_last_error() (free returns void, so it has no other way to tell).
template <class T>
void release(const typename KindOf<T>::Handle* handle, const char* function, const char* what) noexcept {
  if (handle == nullptr) return;
  try {
    std::string why;
    std::shared_ptr<const void> object = registry().remove(token_of(handle), KindOf<T>::kind, &why);
    if (!object) fail(kInvalidHandle, not_live(function, what, KindOf<T>::kind, why).c_str());
    // `object`, the registry's reference, goes here, outside the lock.
  } catch (...) {
    // Only the message can have failed to allocate; the registry is unchanged or done.
    fail(kInvalidHandle, "a free was given a pointer that is not a live handle");
  }
}

// ---------------------------------------------------------------------------------------
// Paths. Each is examined with stat() (std::filesystem::status), never opened, before the
// core sees it: open() on a FIFO blocks until a writer appears, and /dev/zero or a terminal
// never ends, so only a regular file may be read. This leaves the window between the check
// and the core's own open(): a file swapped for a FIFO in between still blocks (the core
// opens by name; closing that would need the core to take a file descriptor).

namespace fs = std::filesystem;

const char* type_name(fs::file_type t) {
  switch (t) {
    case fs::file_type::regular: return "a regular file";
    case fs::file_type::directory: return "a directory";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::socket: return "a socket";
    case fs::file_type::symlink: return "a symbolic link";
    default: return "not a regular file";
  }
}

std::string in_quotes(const std::string& path) { return "'" + path + "'"; }

// A file the call will read: it must exist and be a regular file (symbolic links followed).
void require_regular_file(const std::string& path, const char* function, const char* what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found) {
    throw Error(ErrorCode::kFileNotFound, std::string(function) + ": " + what + " " + in_quotes(path) + ": no such file");
  }
  if (ec) {
    throw Error(ErrorCode::kFileUnreadable, std::string(function) + ": " + what + " " + in_quotes(path) +
                                                ": cannot be examined (" + ec.message() + ")");
  }
  if (st.type() != fs::file_type::regular) {
    throw Error(ErrorCode::kFileUnreadable, std::string(function) + ": " + what + " " + in_quotes(path) + " is " +
                                                type_name(st.type()) + ", not a regular file; refused before opening it");
  }
}

// A path the call will write (atomically: a temporary, then a rename or link over it): it
// may be missing or a regular file, never a directory or a special file, which the rename
// would replace (or, for the folder case, what the caller meant as a folder).
void require_writable_target(const std::string& path, fs::file_type allowed, const char* function,
                             const char* what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found || st.type() == allowed) return;
  if (ec) {
    throw Error(ErrorCode::kWriteFailed, std::string(function) + ": " + what + " " + in_quotes(path) +
                                             ": cannot be examined (" + ec.message() + ")");
  }
  throw Error(ErrorCode::kWriteFailed, std::string(function) + ": " + what + " " + in_quotes(path) + " is " +
                                           type_name(st.type()) + ", not " + type_name(allowed) +
                                           "; refusing to write there");
}

// ---------------------------------------------------------------------------------------
// Limits. Counts the caller sets are capped so that no call runs (practically) forever or
// allocates from an absurd size: the CLI's caps where it has the option (cli/*.cpp), else
// the bound stated beside each constant.

constexpr int kMaxPrefilterWidth = 65536;    // `ibl prefilter --width`, and the core's own max
constexpr int kMaxPrefilterSamples = 1 << 20;  // `ibl prefilter --samples`
constexpr int kMaxProbes = 100000;           // `ibl prefilter --probes`
constexpr int kMaxSkyWidth = 32768;          // `ibl sky --width`, `--sky-width`
constexpr int kMaxPointSamples = 65536;      // `ibl render --samples`: per point, as per pixel
constexpr int kMaxRegions = 65536;           // not a CLI option; far above any real map's count
constexpr size_t kMaxLobes = 1024;           // not a CLI option; one map (and file) each
// Catcher points: the default pixel budget of a map (16384 x 8192). A ratio map finer than
// the largest map it is lit by holds nothing more.
constexpr size_t kMaxPoints = size_t{16384} * 8192;

void require_at_most(long long value, long long limit, const char* function, const char* field) {
  if (value > limit) {
    invalid(std::string(function) + ": " + field + " " + std::to_string(value) + " is over the limit of " +
            std::to_string(limit));
  }
}

ibl::ProgressFn progress_of(ibl_progress_fn fn, void* user) {
  if (fn == nullptr) return {};
  return [fn, user](double fraction) { return fn(fraction, user) != 0; };
}

ibl::Convention convention_of(int c, const char* function) {
  if (c < IBL_CONVENTION_BLENDER || c > IBL_CONVENTION_GLSL) {
    invalid(std::string(function) + ": convention " + std::to_string(c) + " is not 0, 1 or 2");
  }
  return static_cast<ibl::Convention>(c);
}

ibl::Lobe lobe_of(const ibl_lobe& l, const char* function) {
  switch (l.kind) {
    case IBL_LOBE_DIFFUSE: return ibl::Lobe::diffuse();
    case IBL_LOBE_MIRROR: return ibl::Lobe::mirror();
    case IBL_LOBE_PHONG:
      if (!(l.exponent >= 0) || !std::isfinite(l.exponent)) {
        invalid(std::string(function) + ": Phong exponent " + std::to_string(l.exponent) +
                " must be finite and >= 0");
      }
      return ibl::Lobe::phong(l.exponent);
    case IBL_LOBE_GGX:
      if (!(l.roughness >= ibl::kMinGgxRoughness && l.roughness <= 1.0)) {
        invalid(std::string(function) + ": GGX roughness " + std::to_string(l.roughness) +
                " must lie in [0.02, 1] (a smoother material is a mirror)");
      }
      return ibl::Lobe::ggx(l.roughness);
    default: break;
  }
  invalid(std::string(function) + ": lobe kind " + std::to_string(l.kind) + " is not 0, 1, 2 or 3");
}

std::vector<ibl::Lobe> lobes_of(const ibl_lobe* lobes, size_t count, const char* function) {
  if (count == 0) invalid(std::string(function) + ": no lobes given");
  if (count > kMaxLobes) {
    invalid(std::string(function) + ": lobe_count " + std::to_string(count) + " is over the limit of " +
            std::to_string(kMaxLobes));
  }
  require(lobes, function, "lobes");
  std::vector<ibl::Lobe> out;
  out.reserve(count);
  for (size_t i = 0; i < count; ++i) out.push_back(lobe_of(lobes[i], function));
  return out;
}

// ---------------------------------------------------------------------------------------
// Settings: each C struct and its core struct share one list of fields (the *_fields
// functions), used both ways: *_init() copies the core's defaults out, and the entry points
// copy the caller's values in. Booleans are ints and enums are ints in the C structs.

void assign(int& c, bool core) { c = core ? 1 : 0; }
void assign(bool& core, int c) { core = c != 0; }
void assign(int& c, ibl::Method core) { c = static_cast<int>(core); }
void assign(ibl::Method& core, int c) { core = static_cast<ibl::Method>(c); }
void assign(int& c, ibl::Convention core) { c = static_cast<int>(core); }
void assign(ibl::Convention& core, int c) { core = static_cast<ibl::Convention>(c); }
void assign(int& c, ibl::Reader core) { c = static_cast<int>(core); }
void assign(ibl::Reader& core, int c) { core = static_cast<ibl::Reader>(c); }
template <class A, class B>
void assign(A& to, const B& from) {
  to = static_cast<A>(from);
}
struct CoreToC {
  template <class C, class Core>
  void operator()(C& c, const Core& core) const { assign(c, core); }
};
struct CToCore {
  template <class C, class Core>
  void operator()(const C& c, Core& core) const { assign(core, c); }
};

template <class C, class Core, class F>
void load_fields(C& c, Core& core, F f) {
  f(c.replace_nonfinite, core.replace_nonfinite); f(c.max_pixels, core.max_pixels);
  f(c.convention, core.convention);
}

template <class C, class Core, class F>
void sun_fields(C& c, Core& core, F f) {
  f(c.seed_contrast, core.seed_contrast); f(c.grow_contrast, core.grow_contrast);
  f(c.background_radius, core.background_radius); f(c.rim_texels, core.rim_texels);
  f(c.ring_texels, core.ring_texels); f(c.max_regions, core.max_regions);
  f(c.min_share, core.min_share); f(c.max_half_angle, core.max_half_angle);
}

template <class C, class Core, class F>
void prefilter_fields(C& c, Core& core, F f) {
  f(c.method, core.method); f(c.tolerance, core.tolerance); f(c.width, core.width);
  f(c.max_width, core.max_width); f(c.samples, core.samples); f(c.seed, core.seed);
  f(c.verify, core.verify); f(c.probes, core.probes); f(c.reader, core.reader);
}

template <class C, class Core, class F>
void catcher_fields(C& c, Core& core, F f) {
  f(c.sun_samples, core.sun_samples); f(c.env_samples, core.env_samples);
  f(c.occlusion_distance, core.occlusion_distance); f(c.seed, core.seed);
}

// The caller's settings, or the defaults where it passed NULL.
template <class C, void (*Init)(C*)>
C settings_or_default(const C* s) {
  C c;
  Init(&c);
  if (s != nullptr) c = *s;
  return c;
}

ibl::PrefilterSettings prefilter_settings_of(const ibl_prefilter_settings* s, const char* function) {
  const ibl_prefilter_settings c = settings_or_default<ibl_prefilter_settings, ibl_prefilter_settings_init>(s);
  if (c.method < IBL_METHOD_AUTO || c.method > IBL_METHOD_SAMPLED) {
    invalid(std::string(function) + ": method " + std::to_string(c.method) + " is not 0 to 4");
  }
  if (c.reader != IBL_READER_BILINEAR && c.reader != IBL_READER_CUBIC) {
    invalid(std::string(function) + ": reader " + std::to_string(c.reader) + " is not 0 (bilinear) or 1 (cubic)");
  }
  if (!(c.tolerance > 0 && c.tolerance < 1)) {
    invalid(std::string(function) + ": tolerance must be in (0, 1)");
  }
  if (c.width < 0 || c.max_width < 2 || c.samples < 1 || c.probes < 1) {
    invalid(std::string(function) +
            ": width must be >= 0, max_width >= 2, samples and probes >= 1");
  }
  require_at_most(c.width, kMaxPrefilterWidth, function, "settings->width");
  require_at_most(c.max_width, kMaxPrefilterWidth, function, "settings->max_width");
  require_at_most(c.samples, kMaxPrefilterSamples, function, "settings->samples");
  require_at_most(c.probes, kMaxProbes, function, "settings->probes");
  ibl::PrefilterSettings p;
  prefilter_fields(c, p, CToCore{});
  return p;
}

ibl::SaveOptions save_options_of(const ibl_save_settings* s) {
  const ibl_save_settings c = settings_or_default<ibl_save_settings, ibl_save_settings_init>(s);
  ibl::SaveOptions o;
  o.overwrite = c.overwrite != 0;
  o.pixel_type = c.half ? ibl::PixelType::kHalf : ibl::PixelType::kFloat;
  return o;
}

ibl::Vec3 vec_of(const double* v) { return ibl::Vec3(v[0], v[1], v[2]); }

void put(double* out, const ibl::Vec3& v) {
  out[0] = v.x;
  out[1] = v.y;
  out[2] = v.z;
}

void put(double* out, const ibl::Rgb& c) {
  out[0] = c.x;
  out[1] = c.y;
  out[2] = c.z;
}

ibl::OcclusionFn occlusion_of(const ibl_scene* scene, const char* function) {
  ibl::SimpleScene s;
  if (scene != nullptr) {
    if (scene->sphere_count > 0) require(scene->spheres, function, "scene->spheres");
    if (scene->box_count > 0) require(scene->boxes, function, "scene->boxes");
    for (size_t i = 0; i < scene->sphere_count; ++i) {
      s.spheres.push_back({vec_of(scene->spheres[i].center), scene->spheres[i].radius});
    }
    for (size_t i = 0; i < scene->box_count; ++i) {
      s.boxes.push_back({vec_of(scene->boxes[i].lo), vec_of(scene->boxes[i].hi)});
    }
  }
  return ibl::make_occlusion(s);
}

void copy_pixels(const ibl::EnvMap& map, float* rgb, size_t capacity, const char* function) {
  require(rgb, function, "the pixel buffer");
  const size_t need = 3 * map.texel_count();
  if (capacity < need) {
    throw Error(static_cast<ErrorCode>(IBL_ERROR_BUFFER_TOO_SMALL),
                std::string(function) + ": the buffer holds " + std::to_string(capacity) +
                    " floats; the map needs " + std::to_string(need) + " (" +
                    std::to_string(map.width()) + " x " + std::to_string(map.height()) + " x 3)");
  }
  std::memcpy(rgb, map.data(), need * sizeof(float));
}

void copy_hash(const std::string& hash, char* out, size_t size, const char* function) {
  require(out, function, "out");
  if (size < hash.size() + 1) {
    throw Error(static_cast<ErrorCode>(IBL_ERROR_BUFFER_TOO_SMALL),
                std::string(function) + ": the buffer must hold IBL_HASH_SIZE (17) chars");
  }
  std::memcpy(out, hash.c_str(), hash.size() + 1);
}

// The file a map was loaded from is hashed again, so it is checked again: it may have been
// replaced (by a FIFO, say) since.
std::string source_hash_of(const EnvmapObject& map, const char* function) {
  if (!map.from_file) return ibl::map_content_hash(map.map);
  require_regular_file(map.report.path, function, "the map's file");
  return ibl::file_content_hash(map.report.path);
}

std::shared_ptr<SetObject> new_set(std::vector<ibl::PrefilteredMap> maps) {
  auto set = std::make_shared<SetObject>();
  set->maps = std::move(maps);
  for (const ibl::PrefilteredMap& m : set->maps) {
    set->names.push_back(m.lobe.name());
    set->paths.emplace_back();
  }
  return set;
}

// A map from the caller's pixels under the file loader's rules (ibl::envmap_from_pixels), so
// a map given as pixels and the same pixels read from a file agree. The size is checked first
// (a huge size is kTooLarge whatever the buffer), then the buffer, so that a short one has
// this ABI's own status.
std::shared_ptr<EnvmapObject> map_from_pixels(int width, int height, const float* rgb, size_t float_count,
                                              const ibl_load_settings& settings, const char* function) {
  require(rgb, function, "rgb");
  if (settings.max_pixels <= 0) invalid(std::string(function) + ": settings->max_pixels must be > 0");
  ibl::LoadOptions options;
  options.convention = convention_of(settings.convention, function);
  options.max_pixels = settings.max_pixels;
  options.replace_nonfinite = settings.replace_nonfinite != 0;
  const std::string name = "memory";
  try {
    ibl::check_envmap_size(name, width, height, options, nullptr);
    const size_t need = 3 * static_cast<size_t>(std::int64_t{width} * height);
    if (float_count < need) {
      throw Error(static_cast<ErrorCode>(IBL_ERROR_BUFFER_TOO_SMALL),
                  in_quotes(name) + ": the buffer holds " + std::to_string(float_count) + " floats; " +
                      std::to_string(width) + " x " + std::to_string(height) + " x 3 needs " +
                      std::to_string(need));
    }
    ibl::LoadedMap loaded = ibl::envmap_from_pixels(name, width, height, rgb, float_count, options);
    auto m = std::make_shared<EnvmapObject>();
    m->map = std::move(loaded.map);
    m->report = std::move(loaded.report);
    return m;
  } catch (const Error& e) {
    // Name the entry point, as every other message of this ABI does.
    throw Error(e.code(), std::string(function) + ": " + e.what());
  }
}

}  // namespace

extern "C" {

unsigned ibl_version(void) { return IBL_C_VERSION; }

const char* ibl_version_string(void) {
#define IBL_C_STR2(x) #x
#define IBL_C_STR(x) IBL_C_STR2(x)
  return IBL_C_STR(IBL_C_VERSION_MAJOR) "." IBL_C_STR(IBL_C_VERSION_MINOR) "." IBL_C_STR(IBL_C_VERSION_PATCH);
#undef IBL_C_STR
#undef IBL_C_STR2
}

const char* ibl_last_error(void) { return t_fallback != nullptr ? t_fallback : t_message.c_str(); }

ibl_status ibl_last_error_code(void) { return t_code; }

const char* ibl_status_name(int status) {
  if (status == IBL_ERROR_OUT_OF_MEMORY) return "out of memory";
  if (status == IBL_ERROR_BUFFER_TOO_SMALL) return "buffer too small";
  if (status == IBL_ERROR_INVALID_HANDLE) return "invalid handle";
  if (status < IBL_OK || status > IBL_ERROR_INTERNAL) return "unknown error";
  return ibl::error_code_name(static_cast<ErrorCode>(status));
}

// ---------------------------------------------------------------------------------------
// Environment maps

void ibl_load_settings_init(ibl_load_settings* settings) {
  if (settings == nullptr) return;
  ibl::LoadOptions d;
  // The pixel budget follows the memory there is (ibl/memory_budget.h, issue 16), as the
  // command-line tool's does: Blender is not killed for a map it cannot hold.
  d.max_pixels = ibl::memory_pixel_budget(ibl::available_memory_bytes());
  load_fields(*settings, d, CoreToC{});
}

ibl_status ibl_load_map(const char* path, const ibl_load_settings* settings, ibl_envmap** out_map) {
  clear_out(out_map);
  return guarded([&] {
    const char* fn = "ibl_load_map";
    require(out_map, fn, "out_map");
    require(path, fn, "path");
    const ibl_load_settings c = settings_or_default<ibl_load_settings, ibl_load_settings_init>(settings);
    if (c.max_pixels <= 0) invalid("ibl_load_map: max_pixels must be > 0");
    convention_of(c.convention, fn);  // checks the value
    // The core checks the path the same way; done here too so the message names the call.
    require_regular_file(path, fn, "path");
    // (The loader refuses a PNG that would make libpng print: core/src/io/png_precheck.h.)
    ibl::LoadOptions o;
    load_fields(c, o, CToCore{});
    ibl::LoadedMap loaded = ibl::load_envmap(path, o);
    auto m = std::make_shared<EnvmapObject>();
    m->map = std::move(loaded.map);
    m->report = std::move(loaded.report);
    m->from_file = true;
    *out_map = publish<EnvmapObject>(std::move(m));
  });
}

ibl_status ibl_make_sky(int width, ibl_envmap** out_map) {
  clear_out(out_map);
  return guarded([&] {
    require(out_map, "ibl_make_sky", "out_map");
    if (width < 2) invalid("ibl_make_sky: width " + std::to_string(width) + " must be >= 2");
    require_at_most(width, kMaxSkyWidth, "ibl_make_sky", "width");
    auto m = std::make_shared<EnvmapObject>();
    m->map = ibl::make_sky(width, width / 2);
    m->report.path = "builtin:sky";
    m->report.format = "builtin";
    m->report.pixel_type = "float";
    m->report.source_channels = 3;
    *out_map = publish<EnvmapObject>(std::move(m));
  });
}

ibl_status ibl_envmap_from_pixels(int width, int height, const float* rgb, int convention,
                                  ibl_envmap** out_map) {
  clear_out(out_map);
  return guarded([&] {
    const char* fn = "ibl_envmap_from_pixels";
    require(out_map, fn, "out_map");
    // No size is passed: the buffer is trusted to hold width * height * 3 floats, the one
    // thing this entry point cannot check (ibl_envmap_from_pixels_checked can).
    ibl_load_settings c;
    ibl_load_settings_init(&c);
    c.convention = convention;
    size_t trusted = 0;
    if (width > 0 && height > 0 && std::int64_t{width} * height <= c.max_pixels) {
      trusted = 3 * static_cast<size_t>(std::int64_t{width} * height);
    }
    *out_map = publish<EnvmapObject>(map_from_pixels(width, height, rgb, trusted, c, fn));
  });
}

ibl_status ibl_envmap_from_pixels_checked(int width, int height, const float* rgb, size_t float_count,
                                          const ibl_load_settings* settings, ibl_envmap** out_map) {
  clear_out(out_map);
  return guarded([&] {
    const char* fn = "ibl_envmap_from_pixels_checked";
    require(out_map, fn, "out_map");
    const ibl_load_settings c = settings_or_default<ibl_load_settings, ibl_load_settings_init>(settings);
    *out_map = publish<EnvmapObject>(map_from_pixels(width, height, rgb, float_count, c, fn));
  });
}

void ibl_envmap_free(ibl_envmap* map) { release<EnvmapObject>(map, "ibl_envmap_free", "map"); }

ibl_status ibl_envmap_get_info(const ibl_envmap* handle, ibl_envmap_info* out_info) {
  return guarded([&] {
    const auto map = live<EnvmapObject>(handle, "ibl_envmap_get_info", "map");
    require(out_info, "ibl_envmap_get_info", "out_info");
    ibl_envmap_info i{};
    i.width = map->map.width();
    i.height = map->map.height();
    i.convention = static_cast<int>(map->map.convention());
    i.source_channels = map->report.source_channels;
    i.srgb_decoded = map->report.srgb_decoded ? 1 : 0;
    i.nonfinite_count = map->report.nonfinite_count;
    i.negative_count = map->report.negative_count;
    i.warning_count = map->report.warnings.size();
    i.path = map->report.path.c_str();
    i.format = map->report.format.c_str();
    i.pixel_type = map->report.pixel_type.c_str();
    *out_info = i;
  });
}

ibl_status ibl_envmap_warning(const ibl_envmap* handle, size_t index, const char** out_text) {
  if (out_text != nullptr) *out_text = nullptr;
  return guarded([&] {
    const auto map = live<EnvmapObject>(handle, "ibl_envmap_warning", "map");
    require(out_text, "ibl_envmap_warning", "out_text");
    if (index >= map->report.warnings.size()) {
      invalid("ibl_envmap_warning: index " + std::to_string(index) + " of " +
              std::to_string(map->report.warnings.size()) + " warnings");
    }
    *out_text = map->report.warnings[index].c_str();
  });
}

ibl_status ibl_envmap_copy_pixels(const ibl_envmap* handle, float* rgb, size_t capacity) {
  return guarded([&] {
    const auto map = live<EnvmapObject>(handle, "ibl_envmap_copy_pixels", "map");
    copy_pixels(map->map, rgb, capacity, "ibl_envmap_copy_pixels");
  });
}

void ibl_save_settings_init(ibl_save_settings* settings) {
  if (settings == nullptr) return;
  settings->overwrite = 0;
  settings->half = 0;
}

ibl_status ibl_envmap_save(const ibl_envmap* handle, const char* path, const ibl_save_settings* settings) {
  return guarded([&] {
    const char* fn = "ibl_envmap_save";
    const auto map = live<EnvmapObject>(handle, fn, "map");
    require(path, fn, "path");
    require_writable_target(path, fs::file_type::regular, fn, "path");
    ibl::save_envmap(path, map->map, save_options_of(settings));
  });
}

ibl_status ibl_file_content_hash(const char* path, char* out, size_t size) {
  return guarded([&] {
    const char* fn = "ibl_file_content_hash";
    require(path, fn, "path");
    require(out, fn, "out");
    // Checked before the core opens it: /dev/zero would hash forever, a FIFO block.
    require_regular_file(path, fn, "path");
    copy_hash(ibl::file_content_hash(path), out, size, fn);
  });
}

ibl_status ibl_envmap_content_hash(const ibl_envmap* handle, char* out, size_t size) {
  return guarded([&] {
    const auto map = live<EnvmapObject>(handle, "ibl_envmap_content_hash", "map");
    copy_hash(ibl::map_content_hash(map->map), out, size, "ibl_envmap_content_hash");
  });
}

// ---------------------------------------------------------------------------------------
// Analysis

void ibl_sun_settings_init(ibl_sun_settings* settings) {
  if (settings == nullptr) return;
  const ibl::SunSettings d;
  sun_fields(*settings, d, CoreToC{});
}

ibl_status ibl_analyze(const ibl_envmap* handle, const ibl_sun_settings* settings,
                       ibl_progress_fn progress, void* user_data, ibl_analysis** out_analysis) {
  clear_out(out_analysis);
  return guarded([&] {
    const auto map = live<EnvmapObject>(handle, "ibl_analyze", "map");
    require(out_analysis, "ibl_analyze", "out_analysis");
    const ibl_sun_settings c = settings_or_default<ibl_sun_settings, ibl_sun_settings_init>(settings);
    // The core checks the rest; this one sizes a progress count (3 + max_regions) first.
    require_at_most(c.max_regions, kMaxRegions, "ibl_analyze", "settings->max_regions");
    ibl::SunSettings s;
    sun_fields(c, s, CToCore{});
    auto a = std::make_shared<AnalysisObject>();
    a->analysis = ibl::analyze_sun(map->map, s, progress_of(progress, user_data));
    *out_analysis = publish<AnalysisObject>(std::move(a));
  });
}

void ibl_analysis_free(ibl_analysis* analysis) {
  release<AnalysisObject>(analysis, "ibl_analysis_free", "analysis");
}

ibl_status ibl_analysis_get_sun(const ibl_analysis* handle, ibl_sun_info* out) {
  return guarded([&] {
    const auto analysis = live<AnalysisObject>(handle, "ibl_analysis_get_sun", "analysis");
    require(out, "ibl_analysis_get_sun", "out");
    const ibl::SunAnalysis& a = analysis->analysis;
    ibl_sun_info i{};
    i.has_sun = a.has_sun ? 1 : 0;
    i.direction[2] = 1;
    if (a.has_sun) {
      put(i.direction, a.sun.direction);
      i.half_angle = a.sun.half_angle;
      i.extent = a.sun.extent;
      put(i.irradiance, a.sun.irradiance);
      const ibl::BrightRegion& r = a.regions[static_cast<size_t>(a.sun_index)];
      i.share = r.share;
      i.spread_half_angle = r.spread_half_angle;
    }
    put(i.input_power, a.input_power);
    put(i.residual_power, a.residual_power);
    i.regions_found = a.regions_found;
    i.region_count = a.regions.size();
    i.reason = a.reason.c_str();
    *out = i;
  });
}

ibl_status ibl_analysis_region(const ibl_analysis* handle, size_t index, ibl_region_info* out) {
  return guarded([&] {
    const auto analysis = live<AnalysisObject>(handle, "ibl_analysis_region", "analysis");
    require(out, "ibl_analysis_region", "out");
    const ibl::SunAnalysis& a = analysis->analysis;
    if (index >= a.regions.size()) {
      invalid("ibl_analysis_region: index " + std::to_string(index) + " of " +
              std::to_string(a.regions.size()) + " regions");
    }
    const ibl::BrightRegion& r = a.regions[index];
    ibl_region_info i{};
    put(i.direction, r.light.direction);
    i.half_angle = r.light.half_angle;
    i.extent = r.light.extent;
    put(i.irradiance, r.light.irradiance);
    i.share = r.share;
    i.spread_half_angle = r.spread_half_angle;
    i.solid_angle = r.solid_angle;
    i.peak_luminance = r.peak_luminance;
    i.peak_contrast = r.peak_contrast;
    i.texels = r.texels;
    i.peak_x = r.peak_x;
    i.peak_y = r.peak_y;
    *out = i;
  });
}

ibl_status ibl_analysis_residual(const ibl_analysis* handle, ibl_envmap** out_map) {
  clear_out(out_map);
  return guarded([&] {
    const auto analysis = live<AnalysisObject>(handle, "ibl_analysis_residual", "analysis");
    require(out_map, "ibl_analysis_residual", "out_map");
    auto m = std::make_shared<EnvmapObject>();
    m->map = analysis->analysis.residual;
    m->report.path = "memory";
    m->report.format = "memory";
    m->report.pixel_type = "float";
    m->report.source_channels = 3;
    *out_map = publish<EnvmapObject>(std::move(m));
  });
}

ibl_status ibl_analysis_write_residual(const ibl_analysis* handle, const char* path,
                                       const ibl_save_settings* settings) {
  return guarded([&] {
    const char* fn = "ibl_analysis_write_residual";
    const auto analysis = live<AnalysisObject>(handle, fn, "analysis");
    require(path, fn, "path");
    require_writable_target(path, fs::file_type::regular, fn, "path");
    ibl::save_envmap(path, analysis->analysis.residual, save_options_of(settings));
  });
}

// ---------------------------------------------------------------------------------------
// Prefiltering

void ibl_prefilter_settings_init(ibl_prefilter_settings* settings) {
  if (settings == nullptr) return;
  const ibl::PrefilterSettings d;
  prefilter_fields(*settings, d, CoreToC{});
}

ibl_status ibl_prefilter(const ibl_envmap* handle, const ibl_lobe* lobes, size_t lobe_count,
                         const ibl_prefilter_settings* settings, ibl_progress_fn progress,
                         void* user_data, ibl_prefiltered_set** out_set) {
  clear_out(out_set);
  return guarded([&] {
    const auto map = live<EnvmapObject>(handle, "ibl_prefilter", "map");
    require(out_set, "ibl_prefilter", "out_set");
    const std::vector<ibl::Lobe> l = lobes_of(lobes, lobe_count, "ibl_prefilter");
    const ibl::PrefilterSettings s = prefilter_settings_of(settings, "ibl_prefilter");
    *out_set = publish<SetObject>(new_set(ibl::prefilter(map->map, l, s, progress_of(progress, user_data))));
  });
}

void ibl_prefiltered_set_free(ibl_prefiltered_set* set) {
  release<SetObject>(set, "ibl_prefiltered_set_free", "set");
}

ibl_status ibl_prefiltered_set_count(const ibl_prefiltered_set* handle, size_t* out_count) {
  return guarded([&] {
    const auto set = live<SetObject>(handle, "ibl_prefiltered_set_count", "set");
    require(out_count, "ibl_prefiltered_set_count", "out_count");
    *out_count = set->maps.size();
  });
}

ibl_status ibl_prefiltered_set_info(const ibl_prefiltered_set* handle, size_t index,
                                    ibl_prefiltered_info* out_info) {
  return guarded([&] {
    const auto set = live<SetObject>(handle, "ibl_prefiltered_set_info", "set");
    require(out_info, "ibl_prefiltered_set_info", "out_info");
    if (index >= set->maps.size()) {
      invalid("ibl_prefiltered_set_info: index " + std::to_string(index) + " of " +
              std::to_string(set->maps.size()) + " maps");
    }
    const ibl::PrefilteredMap& m = set->maps[index];
    const ibl::AccuracyReport& r = m.report;
    ibl_prefiltered_info i{};
    i.lobe.kind = static_cast<int>(m.lobe.kind);
    i.lobe.exponent = m.lobe.exponent;
    i.lobe.roughness = m.lobe.roughness;
    i.name = set->names[index].c_str();
    i.method = ibl::method_name(r.method);
    i.detail = r.detail.c_str();
    i.path = set->paths[index].c_str();
    i.width = r.width;
    i.height = r.height;
    i.reused = set->reused.empty() ? 0 : (set->reused[index] ? 1 : 0);
    i.verified = r.verified ? 1 : 0;
    i.probes = r.probes;
    i.peak = r.peak;
    i.expected_error = r.expected_error;
    i.measured_mean = r.measured_mean;
    i.measured_max = r.measured_max;
    i.seconds = r.seconds;
    *out_info = i;
  });
}

ibl_status ibl_prefiltered_set_copy_pixels(const ibl_prefiltered_set* handle, size_t index,
                                           float* rgb, size_t capacity) {
  return guarded([&] {
    const auto set = live<SetObject>(handle, "ibl_prefiltered_set_copy_pixels", "set");
    if (index >= set->maps.size()) {
      invalid("ibl_prefiltered_set_copy_pixels: index " + std::to_string(index) + " of " +
              std::to_string(set->maps.size()) + " maps");
    }
    copy_pixels(set->maps[index].map, rgb, capacity, "ibl_prefiltered_set_copy_pixels");
  });
}

void ibl_write_settings_init(ibl_write_settings* settings) {
  if (settings == nullptr) return;
  const ibl::PrefilterFolderOptions d;
  settings->overwrite = d.overwrite ? 1 : 0;
  settings->half = 0;
  settings->source_path = nullptr;
  settings->reuse = 0;
}

ibl_status ibl_prefilter_to_files(const ibl_envmap* handle, const ibl_lobe* lobes, size_t lobe_count,
                                  const ibl_prefilter_settings* settings, const char* dir,
                                  const ibl_write_settings* write_settings,
                                  ibl_progress_fn progress, void* user_data,
                                  ibl_prefiltered_set** out_set) {
  clear_out(out_set);
  return guarded([&] {
    const char* fn = "ibl_prefilter_to_files";
    const auto map = live<EnvmapObject>(handle, fn, "map");
    require(dir, fn, "dir");
    // The core reads an existing manifest and maps only once it has checked they are
    // regular files; the folder itself is checked here.
    require_writable_target(dir, fs::file_type::directory, fn, "dir");
    const std::vector<ibl::Lobe> l = lobes_of(lobes, lobe_count, fn);
    const ibl::PrefilterSettings s = prefilter_settings_of(settings, fn);
    const ibl_write_settings w = settings_or_default<ibl_write_settings, ibl_write_settings_init>(write_settings);
    ibl::PrefilterFolderOptions o;
    o.reuse = w.reuse != 0;
    o.overwrite = w.overwrite != 0;
    o.pixel_type = w.half ? ibl::PixelType::kHalf : ibl::PixelType::kFloat;
    // A source file that cannot be hashed is refused before the work.
    ibl::PrefilterSource src;
    if (w.source_path != nullptr) {
      src.path = w.source_path;
      require_regular_file(src.path, fn, "write_settings->source_path");
      src.hash = ibl::file_content_hash(src.path);
    } else {
      src.path = map->report.path;
      src.hash = source_hash_of(*map, fn);
    }
    src.width = map->map.width();
    src.height = map->map.height();
    ibl::PrefilterFolderResult r =
        ibl::prefilter_into_folder(map->map, l, s, dir, src, o, progress_of(progress, user_data));
    if (out_set != nullptr) {
      std::shared_ptr<SetObject> set = new_set(std::move(r.maps));
      set->paths = std::move(r.paths);
      set->reused = std::move(r.reused);
      *out_set = publish<SetObject>(std::move(set));
    }
  });
}

ibl_status ibl_prefilter_reusable(const char* dir, const char* source_hash, const ibl_lobe* lobes,
                                  size_t lobe_count, int* out_flags) {
  return guarded([&] {
    const char* fn = "ibl_prefilter_reusable";
    require(dir, fn, "dir");
    require(source_hash, fn, "source_hash");
    require(out_flags, fn, "out_flags");
    const std::vector<ibl::Lobe> l = lobes_of(lobes, lobe_count, fn);
    const std::vector<bool> r = ibl::reusable_maps(dir, source_hash, l);
    for (size_t i = 0; i < r.size(); ++i) out_flags[i] = r[i] ? 1 : 0;
  });
}

ibl_status ibl_lobe_name(const ibl_lobe* lobe, char* out, size_t size) {
  return guarded([&] {
    const char* fn = "ibl_lobe_name";
    require(lobe, fn, "lobe");
    require(out, fn, "out");
    const std::string name = lobe_of(*lobe, fn).name();
    if (size < name.size() + 1) {
      throw Error(static_cast<ErrorCode>(IBL_ERROR_BUFFER_TOO_SMALL),
                  std::string(fn) + ": the buffer must hold " + std::to_string(name.size() + 1) + " chars");
    }
    std::memcpy(out, name.c_str(), name.size() + 1);
  });
}

ibl_status ibl_default_exponents(double* out, size_t capacity, size_t* out_count) {
  return guarded([&] {
    require(out_count, "ibl_default_exponents", "out_count");
    if (capacity > 0) require(out, "ibl_default_exponents", "out");
    const std::vector<double> e = ibl::default_phong_exponents();
    for (size_t i = 0; i < e.size() && i < capacity; ++i) out[i] = e[i];
    *out_count = e.size();
  });
}

ibl_status ibl_dfg_write(const char* path, int size, int overwrite, double* out_error) {
  return guarded([&] {
    require(path, "ibl_dfg_write", "path");
    if (size < 2 || size > 1024) invalid("ibl_dfg_write: size " + std::to_string(size) + " is not in [2, 1024]");
    ibl::check_envmap_name(path);
    const ibl::DfgTable table = ibl::make_dfg_table(size);
    ibl::SaveOptions save;
    save.overwrite = overwrite != 0;
    ibl::save_envmap(path, ibl::dfg_image(table), save);
    if (out_error) *out_error = table.quadrature_error;
  });
}

double ibl_roughness_to_exponent(double roughness) {
  // NaN has no exponent; the core's clamp would pass it through as r = NaN.
  return std::isnan(roughness) ? roughness : ibl::phong_exponent_for_roughness(roughness);
}

double ibl_exponent_to_roughness(double exponent) {
  return std::isnan(exponent) ? exponent : ibl::roughness_for_phong_exponent(exponent);
}

double ibl_mirror_exponent(void) { return ibl::kMirrorExponent; }

// ---------------------------------------------------------------------------------------
// Sun shadows and the catcher

void ibl_catcher_settings_init(ibl_catcher_settings* settings) {
  if (settings == nullptr) return;
  const ibl::CatcherSettings d;
  catcher_fields(*settings, d, CoreToC{});
}

ibl_status ibl_catcher_ratio(const ibl_analysis* handle, const ibl_plane* plane,
                             const ibl_scene* scene, const ibl_catcher_settings* settings,
                             const double* points, size_t point_count, float* out_rgb,
                             ibl_progress_fn progress, void* user_data) {
  return guarded([&] {
    const char* fn = "ibl_catcher_ratio";
    const auto analysis = live<AnalysisObject>(handle, fn, "analysis");
    require(plane, fn, "plane");
    const ibl_catcher_settings c = settings_or_default<ibl_catcher_settings, ibl_catcher_settings_init>(settings);
    require_at_most(c.sun_samples, kMaxPointSamples, fn, "settings->sun_samples");
    require_at_most(c.env_samples, kMaxPointSamples, fn, "settings->env_samples");
    require_at_most(static_cast<long long>(point_count), static_cast<long long>(kMaxPoints), fn, "point_count");
    if (point_count == 0) return;
    require(points, fn, "points");
    require(out_rgb, fn, "out_rgb");
    ibl::CatcherSettings s;
    catcher_fields(c, s, CToCore{});
    const ibl::SunAnalysis& a = analysis->analysis;
    // Without a sun the catcher sees only the residual (which is then the whole map).
    const ibl::DiskLight sun = a.has_sun ? a.sun : ibl::DiskLight{};
    const ibl::ShadowCatcher catcher({vec_of(plane->point), vec_of(plane->normal)}, sun,
                                     a.residual, occlusion_of(scene, fn), s);
    std::vector<ibl::Vec3> p;
    p.reserve(point_count);
    for (size_t i = 0; i < point_count; ++i) p.push_back(vec_of(points + 3 * i));
    const std::vector<ibl::Rgb> r = ibl::ratio_map(catcher, p, progress_of(progress, user_data));
    for (size_t i = 0; i < r.size(); ++i) {
      out_rgb[3 * i + 0] = r[i].x;
      out_rgb[3 * i + 1] = r[i].y;
      out_rgb[3 * i + 2] = r[i].z;
    }
  });
}

ibl_status ibl_sun_visibility(const ibl_analysis* handle, const ibl_scene* scene,
                              const double* normal, const double* points, size_t point_count,
                              int samples, uint32_t seed, double* out_visibility) {
  return guarded([&] {
    const char* fn = "ibl_sun_visibility";
    const auto analysis = live<AnalysisObject>(handle, fn, "analysis");
    require(normal, fn, "normal");
    if (samples < 1) invalid(std::string(fn) + ": samples must be >= 1");
    require_at_most(samples, kMaxPointSamples, fn, "samples");
    require_at_most(static_cast<long long>(point_count), static_cast<long long>(kMaxPoints), fn, "point_count");
    if (point_count == 0) return;
    require(points, fn, "points");
    require(out_visibility, fn, "out_visibility");
    const ibl::SunAnalysis& a = analysis->analysis;
    const ibl::OcclusionFn occ = occlusion_of(scene, fn);
    const ibl::Vec3 n = vec_of(normal);
    for (size_t i = 0; i < point_count; ++i) {
      // No sun: nothing to shadow (the convention sun_visibility uses for a sun below the
      // horizon). The inputs are still checked, so a bad point is an error either way.
      const ibl::Vec3 pt = vec_of(points + 3 * i);
      if (!a.has_sun) {
        if (!std::isfinite(pt.x) || !std::isfinite(pt.y) || !std::isfinite(pt.z)) {
          invalid(std::string(fn) + ": point " + std::to_string(i) + " is not finite");
        }
        out_visibility[i] = 1.0;
        continue;
      }
      out_visibility[i] =
          ibl::sun_visibility(pt, n, a.sun, occ, samples, ibl::point_seed(seed, i));
    }
  });
}

}  // extern "C"
