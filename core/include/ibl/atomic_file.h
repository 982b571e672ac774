// Files written whole or not at all, and never over a user's file unless asked: the one way
// the library and the CLI write every output (images, manifests, scripts, reports).
//
// The bytes go to a temporary file beside the destination that this writer creates itself
// (O_CREAT | O_EXCL | O_NOFOLLOW, under a name with a random part): nothing that was there
// before, a file or a symbolic link an attacker planted, is ever opened, truncated or followed.
// Every write and the close are checked, so a full disk or an I/O error is an error, never a
// short file reported as written. commit() then moves the file in place. Without `overwrite`,
// a hard link puts it there, which fails with EEXIST instead of replacing a file that appeared
// since any check; where the file system has no hard links, a checked rename is the fallback.
// With `overwrite`, a rename replaces the old file in one step, so readers see the old or the
// new file, never a mix. An AtomicFile destroyed uncommitted (an error, a cancel) removes its
// temporary.
//
// AtomicFileSet does the same for files that belong together (a prefiltered set and its
// manifest, a render's EXR and PNG, a POV-Ray scene and its map): all are written to their
// temporaries first, and only when every one is complete are they moved in place; if a move
// fails, those already moved are taken back (new files removed, replaced ones restored from a
// hard-linked backup), so the user sees the whole set or what was there before.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace ibl {

class AtomicFile {
 public:
  // Checks the destination before any work: refuses an existing file (kFileExists) unless
  // `overwrite`, a missing folder and a folder that cannot be written (kWriteFailed); then
  // creates the temporary.
  AtomicFile(std::string destination, bool overwrite);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // The temporary: in the destination's folder, hidden, ending in the destination's extension.
  const std::string& temporary_path() const { return temporary_; }
  const std::string& destination() const { return destination_; }
  bool overwrite() const { return overwrite_; }

  // The temporary's open descriptor (-1 once closed), for writers that take one.
  int fd() const { return fd_; }

  // Appends `size` bytes; throws kWriteFailed with the system's reason (e.g. "No space left
  // on device"), naming the destination.
  void write(const void* data, std::size_t size);

  // Flushes and closes the temporary, checking both (NFS and full disks report late); throws
  // kWriteFailed. Called by commit() if not before; idempotent.
  void close_temporary();

  // Throws kWriteFailed naming the destination with `what` (for writers that report their
  // own failures, such as OpenImageIO).
  [[noreturn]] void fail(const std::string& what) const;

  // Moves the finished temporary file in place; throws kFileExists or kWriteFailed (and then
  // has removed the temporary).
  void commit();

 private:
  friend class AtomicFileSet;
  // commit() for a set: with `backup`, an existing destination is first hard-linked to a
  // hidden name so that AtomicFileSet can restore it.
  void commit_into_set(bool backup);

  std::string destination_;
  std::string temporary_;
  std::string backup_;         // the old destination's hard-linked copy, while a set commits
  bool overwrite_;
  bool committed_ = false;
  bool existed_ = false;       // the destination existed when committed (replaced)
  int fd_ = -1;
};

class AtomicFileSet {
 public:
  explicit AtomicFileSet(bool overwrite) : overwrite_(overwrite) {}
  ~AtomicFileSet();
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;

  // A new member, checked and with its temporary created now (AtomicFile's constructor).
  // Refuses (kInvalidArgument) a destination listed twice.
  AtomicFile& add(const std::string& destination);
  // The same with its own overwrite rule (e.g. a manifest that may always be replaced).
  AtomicFile& add(const std::string& destination, bool overwrite);

  // Every member in place, or none of them (see the header's comment); throws what the
  // failing member's commit threw.
  void commit();

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
  bool overwrite_;
};

// Writes `bytes` to `path` through an AtomicFile.
void write_file_atomically(const std::string& path, const std::string& bytes, bool overwrite);

}  // namespace ibl
