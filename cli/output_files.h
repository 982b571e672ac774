// The commands' output files: refused before any work when one exists (unless --force), and
// written as one ibl::AtomicFileSet per command, so Ctrl-C, a full disk or an error part-way
// never leaves half a file or half a set, and nothing is replaced without --force.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ibl/atomic_file.h"
#include "ibl/envmap.h"
#include "ibl/error.h"
#include "ibl/image_io.h"

namespace ibl_cli {

// Throws kFileExists naming the first of `paths` (empty ones are skipped) that exists.
void refuse_existing(const std::vector<std::string>& paths, bool force);

// The library says "ask to overwrite"; on the command line, the way to ask is --force.
template <class F>
void with_force_hint(F&& f) {
  try {
    f();
  } catch (const ibl::Error& e) {
    if (e.code() != ibl::ErrorCode::kFileExists) throw;
    throw ibl::Error(e.code(), std::string(e.what()) + " (use --force to replace)");
  }
}

// A command's outputs: each add_* writes its file's temporary now; commit() puts them all in
// place together, or none (a failure or a Ctrl-C before then leaves the user's files as they
// were).
class OutputSet {
 public:
  explicit OutputSet(bool force) : set_(force) {}
  void add_map(const std::string& path, const ibl::EnvMap& map, const ibl::SaveOptions& options);
  void add_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);
  void add_text(const std::string& path, const std::string& text);
  void commit();

 private:
  ibl::AtomicFileSet set_;
};

// Writes `text` to `path` atomically; replaces an existing file only with `force`.
void write_text_output(const std::string& path, const std::string& text, bool force);

}  // namespace ibl_cli
