// Finding and loading libibl_oiio.so (oiio_module.h).
#include <dlfcn.h>
#include <link.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "ibl/error.h"
#include "oiio_module.h"

namespace ibl {

namespace {

constexpr const char* kModuleName = "libibl_oiio.so";

// The folder of the binary (executable or shared library) this function is linked into, as an
// absolute path, or "" if it cannot be told. dladdr names a shared library by its path but
// the main program by its argv[0] ("ibl" when run through PATH: relative to wherever the
// user stands), so the main program is /proc/self/exe.
std::string own_folder() {
  Dl_info info{};
  link_map* map = nullptr;
  if (dladdr1(reinterpret_cast<void*>(&own_folder), &info, reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP) == 0) {
    return {};
  }
  std::string file = (map && map->l_name && map->l_name[0] != '\0') ? map->l_name : "";
  if (file.empty()) {
    std::error_code ec;
    file = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    if (ec) return {};
  }
  if (file.empty() || file[0] != '/') return {};
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(file, ec);
  return ec ? std::string() : p.parent_path().string();
}

struct Loaded {
  const IblOiioApi* api = nullptr;
  std::string failure;  // every place looked, with the reason
};

Loaded load() {
  std::vector<std::string> candidates;
  const std::string folder = own_folder();
  if (const char* env = std::getenv("IBL_OIIO_MODULE"); env && *env) {
    candidates.emplace_back(env);  // the user's choice, alone: a wrong path is an error, not skipped
  } else {
    if (!folder.empty()) candidates.push_back(folder + "/" + kModuleName);
#if defined(IBL_OIIO_MODULE_BUILD_PATH) && defined(IBL_BUILD_TREE)
    // The build path only for binaries of that build tree (the tests, whose executables sit in
    // other folders than the module): a copy installed elsewhere never loads from it.
    std::error_code ec;
    const std::string tree = std::filesystem::weakly_canonical(IBL_BUILD_TREE, ec).string();
    if (folder.size() > tree.size() && folder.compare(0, tree.size(), tree) == 0 && folder[tree.size()] == '/') {
      candidates.emplace_back(IBL_OIIO_MODULE_BUILD_PATH);
    }
#endif
  }
  Loaded result;
  for (const std::string& path : candidates) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      result.failure += "; " + path + ": no such file";
      continue;
    }
    // RTLD_LOCAL: OpenImageIO's symbols stay out of the global scope (Blender has its own).
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      result.failure += "; " + path + ": " + (why ? why : "dlopen failed");
      continue;
    }
    using Entry = const IblOiioApi* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "ibl_oiio_api"));
    const IblOiioApi* api = entry ? entry() : nullptr;
    if (!api || api->version != kIblOiioApiVersion) {
      result.failure += "; " + path + ": not a libibl_oiio module of this version";
      continue;  // left loaded: unloading a library that ran constructors is not safe
    }
    result.api = api;
    return result;
  }
  return result;
}

}  // namespace

const IblOiioApi& oiio_module(const std::string& why) {
  static const Loaded loaded = load();  // once, thread-safely (C++11 static initialisation)
  if (!loaded.api) {
    throw Error(ErrorCode::kInternal, why + ": needs OpenImageIO, whose module " + kModuleName +
                                          " could not be loaded" + loaded.failure +
                                          " (set IBL_OIIO_MODULE to its path)");
  }
  return *loaded.api;
}

}  // namespace ibl
