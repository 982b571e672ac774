// What the harnesses share: a private RAM-backed folder for inputs that the library reads only
// from paths, the one-thread setup, and how a broken property is reported.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace ibl_fuzz {

// Keeps OpenImageIO, OpenEXR and oneTBB to one thread (the fuzzers share two cores with
// other work, and a bug found on one thread replays without a race) and makes the folder.
// Called from each harness's LLVMFuzzerInitialize; later calls do nothing.
void init();

// The folder: ibl-fuzz-XXXXXX in $IBL_FUZZ_TMP (scripts/fuzz.sh sets it) or /dev/shm (a tmpfs,
// so writing each input costs no disk I/O), removed at a normal exit. One per process, so
// -jobs and -fork runs do not collide.
const std::string& folder();

// A file in folder() holding one input, removed when this goes out of scope, so that an input
// written with one extension is never read back under another's name.
class TempInput {
 public:
  TempInput(const std::string& name, const std::uint8_t* data, std::size_t size);
  ~TempInput();
  TempInput(const TempInput&) = delete;
  TempInput& operator=(const TempInput&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The extension an image of these bytes would carry: by its magic number (OpenEXR, Radiance,
// PNG, TIFF), else one of the four chosen by the length, so every reader gets malformed
// headers too.
const char* image_extension(const std::uint8_t* data, std::size_t size);

// Whether a check of a bug already reported is to be skipped: IBL_FUZZ_KNOWN holds its name
// (comma-separated names), so that a long run can go on finding others (tests/fuzz/README.md).
bool known(const char* name);

// A property the library promises does not hold: print it and abort, which libFuzzer
// reports as a crash with this stack and saves the input.
[[noreturn]] void fail(const std::string& what);

}  // namespace ibl_fuzz
