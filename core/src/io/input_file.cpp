#include "ibl/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "ibl/error.h"

namespace ibl {

namespace {

std::string quoted(const std::string& path) { return "'" + path + "'"; }

}  // namespace

InputFile::InputFile(const std::string& path, std::int64_t max_bytes, const char* what)
    : path_(path), max_bytes_(max_bytes) {
  // O_NONBLOCK: should the name be swapped for a FIFO after any check, open() still returns
  // at once; the fstat below then refuses it.
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR) throw Error(ErrorCode::kFileNotFound, quoted(path) + ": no such file");
    throw Error(ErrorCode::kFileUnreadable,
                quoted(path) + ": cannot open the " + what + " (" + std::strerror(err) + ")");
  }
  struct stat st;
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    ::close(fd_);
    throw Error(ErrorCode::kFileUnreadable, quoted(path) + ": " + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw Error(ErrorCode::kFileUnreadable,
                quoted(path) + (S_ISDIR(st.st_mode) ? ": is a folder" : ": is not a regular file (a device, FIFO or socket)") +
                    ", not a " + what);
  }
  size_ = static_cast<std::int64_t>(st.st_size);
  if (max_bytes >= 0 && size_ > max_bytes) {
    ::close(fd_);
    throw Error(ErrorCode::kTooLarge, quoted(path) + ": " + std::to_string(size_) + " bytes, over the limit of " +
                                          std::to_string(max_bytes) + " bytes for a " + what);
  }
  // Back to blocking reads for a regular file (O_NONBLOCK has no effect on them anyway).
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t InputFile::read(void* buffer, std::size_t size) {
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, size);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno == EINTR) continue;
    throw Error(ErrorCode::kFileUnreadable, quoted(path_) + ": read error (" + std::strerror(errno) + ")");
  }
}

std::string InputFile::read_all() {
  std::string out;
  out.reserve(static_cast<std::size_t>(size_));
  char buf[1 << 16];
  for (;;) {
    const std::size_t n = read(buf, sizeof buf);
    if (n == 0) break;
    out.append(buf, n);
    if (max_bytes_ >= 0 && static_cast<std::int64_t>(out.size()) > max_bytes_) {
      out.resize(static_cast<std::size_t>(max_bytes_));
      break;
    }
  }
  return out;
}

std::string read_input_file(const std::string& path, std::int64_t max_bytes, const char* what) {
  return InputFile(path, max_bytes, what).read_all();
}

}  // namespace ibl
