#include "fuzz_support.h"

#include <ImfThreading.h>
#include <OpenImageIO/imageio.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>

namespace ibl_fuzz {

namespace {

std::string& folder_storage() {
  static std::string path;
  return path;
}

void remove_folder() {
  std::error_code ec;
  if (!folder_storage().empty()) std::filesystem::remove_all(folder_storage(), ec);
}

}  // namespace

void init() {
  static bool done = false;
  if (done) return;
  done = true;
  // Held for the life of the process: oneTBB's limit lasts while the object exists.
  static const auto one_thread = std::make_unique<tbb::global_control>(
      tbb::global_control::max_allowed_parallelism, 1);
  OIIO::attribute("threads", 1);
  OIIO::attribute("exr_threads", 1);
  // EXR is read by OpenEXR itself (core/src/io/exr_file.h), which keeps a count the core
  // leaves alone once set.
  Imf::setGlobalThreadCount(1);
  // scripts/fuzz.sh's folder for the run (which it removes); else /dev/shm where it exists
  // (Debian always has it); else TMPDIR.
  const char* run = std::getenv("IBL_FUZZ_TMP");
  std::string base = run && *run ? run : "/dev/shm";
  if (!std::filesystem::is_directory(base)) {
    const char* tmp = std::getenv("TMPDIR");
    base = tmp && *tmp ? tmp : "/tmp";
  }
  std::string pattern = base + "/ibl-fuzz-XXXXXX";
  if (!mkdtemp(pattern.data())) fail("cannot make a folder under " + base);
  folder_storage() = pattern;
  std::atexit(remove_folder);
}

const std::string& folder() { return folder_storage(); }

TempInput::TempInput(const std::string& name, const std::uint8_t* data, std::size_t size)
    : path_(folder() + "/" + name) {
  std::FILE* f = std::fopen(path_.c_str(), "wb");
  if (!f) fail("cannot write " + path_);
  const bool ok = size == 0 || std::fwrite(data, 1, size, f) == size;
  if (std::fclose(f) != 0 || !ok) fail("cannot write " + path_);
}

TempInput::~TempInput() { std::remove(path_.c_str()); }

const char* image_extension(const std::uint8_t* data, std::size_t size) {
  auto starts = [&](const char* magic, std::size_t n) {
    return size >= n && std::memcmp(data, magic, n) == 0;
  };
  if (starts("\x76\x2f\x31\x01", 4)) return ".exr";
  if (starts("#?", 2)) return ".hdr";
  if (starts("\x89PNG", 4)) return ".png";
  if (starts("II*\0", 4) || starts("MM\0*", 4)) return ".tif";
  static const char* const kByLength[] = {".exr", ".hdr", ".png", ".tif"};
  return kByLength[size % 4];
}

bool known(const char* name) {
  const char* list = std::getenv("IBL_FUZZ_KNOWN");
  if (!list) return false;
  const std::string padded = "," + std::string(list) + ",";
  return padded.find("," + std::string(name) + ",") != std::string::npos;
}

void fail(const std::string& what) {
  std::fprintf(stderr, "ibl fuzz property broken: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace ibl_fuzz
