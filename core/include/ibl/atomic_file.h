// Files written whole or not at all, and never over a user's file unless asked: the one way
// the library and the CLI write every output (images, manifests, scripts, reports).
//
// The bytes go to a temporary file beside the destination, with a name no other writer (thread
// or process) uses; commit() then moves it in place. Without `overwrite`, a hard link puts it
// there, which fails with EEXIST instead of replacing a file that appeared since any check;
// where the file system has no hard links, a checked rename is the fallback. With `overwrite`,
// a rename replaces the old file in one step, so readers see the old or the new file, never a
// mix. An AtomicFile that is destroyed uncommitted (an error, a cancel) removes its temporary.
#pragma once

#include <string>

namespace ibl {

class AtomicFile {
 public:
  // Checks the destination before any work: refuses an existing file (kFileExists) unless
  // `overwrite`, and a missing folder (kWriteFailed).
  AtomicFile(std::string destination, bool overwrite);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Where to write: in the destination's folder, hidden, ending in the destination's
  // extension (so OpenImageIO picks the same format).
  const std::string& temporary_path() const { return temporary_; }
  const std::string& destination() const { return destination_; }

  // Moves the finished temporary file in place; throws kFileExists or kWriteFailed (and then
  // has removed the temporary).
  void commit();

 private:
  std::string destination_;
  std::string temporary_;
  bool overwrite_;
  bool committed_ = false;
};

// Writes `bytes` to `path` through an AtomicFile.
void write_file_atomically(const std::string& path, const std::string& bytes, bool overwrite);

}  // namespace ibl
