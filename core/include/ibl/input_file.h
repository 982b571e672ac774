// Opening a file the library reads (a map's hash, a scene, a manifest, an sIBL file): only a
// regular file, never a FIFO, a device or a folder, whose read would block (a FIFO with no
// writer), never end (/dev/zero) or fail obscurely; and within a size limit, checked before
// reading from the size on disk. Errors name the file and say what is wrong.
#pragma once

#include <cstdint>
#include <string>

namespace ibl {

// An open, regular file: the descriptor is closed on destruction.
class InputFile {
 public:
  // Throws Error: kFileNotFound (missing), kFileUnreadable (a folder, not a regular file, a
  // symbolic link loop, no permission), kTooLarge (over max_bytes; -1 for no limit).
  // `what` names the file's role in messages ("scene file", "manifest", ...).
  InputFile(const std::string& path, std::int64_t max_bytes, const char* what);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::int64_t size() const { return size_; }
  // Reads up to `size` bytes; returns how many (0 at the end); throws kFileUnreadable.
  std::size_t read(void* buffer, std::size_t size);
  // The whole file (at most max_bytes: a file that grew since it was opened is cut there).
  std::string read_all();

 private:
  std::string path_;
  std::int64_t max_bytes_;
  std::int64_t size_ = 0;
  int fd_ = -1;
};

// InputFile(path, max_bytes, what).read_all().
std::string read_input_file(const std::string& path, std::int64_t max_bytes, const char* what);

}  // namespace ibl
