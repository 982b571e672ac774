// The commands' output files: refused before any work when one exists (unless --force), and
// written atomically through ibl::AtomicFile, so Ctrl-C or an error never leaves half a file
// and nothing is replaced without --force.
#pragma once

#include <string>
#include <vector>

#include "ibl/error.h"

namespace ibl_cli {

// Throws kFileExists naming the first of `paths` (empty ones are skipped) that exists.
void refuse_existing(const std::vector<std::string>& paths, bool force);

// Writes `text` to `path` atomically; replaces an existing file only with `force`.
void write_text_output(const std::string& path, const std::string& text, bool force);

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

}  // namespace ibl_cli
