#include "fd_write_proxy.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace ibl {

FdWriteProxy::FdWriteProxy(int fd, const std::string& name)
    : OIIO::Filesystem::IOProxy(name, Write), fd_(fd) {}

bool FdWriteProxy::seek(int64_t offset) {
  if (offset < 0) return false;
  m_pos = offset;
  return true;
}

size_t FdWriteProxy::write(const void* buf, size_t size) {
  const size_t n = pwrite(buf, size, m_pos);
  m_pos += static_cast<int64_t>(n);
  return n;
}

size_t FdWriteProxy::pwrite(const void* buf, size_t size, int64_t offset) {
  const char* p = static_cast<const char*>(buf);
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pwrite(fd_, p + done, size - done, static_cast<off_t>(offset) + static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (failure_.empty()) failure_ = n < 0 ? std::strerror(errno) : "the system wrote nothing";
      break;
    }
    done += static_cast<size_t>(n);
  }
  end_ = std::max(end_, offset + static_cast<int64_t>(done));
  return done;
}

// Some writers read back what they wrote (OpenEXR's line offset table); allow it.
size_t FdWriteProxy::read(void* buf, size_t size) {
  const size_t n = pread(buf, size, m_pos);
  m_pos += static_cast<int64_t>(n);
  return n;
}

size_t FdWriteProxy::pread(void* buf, size_t size, int64_t offset) {
  for (;;) {
    const ssize_t n = ::pread(fd_, buf, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    return n < 0 ? 0 : static_cast<size_t>(n);
  }
}

}  // namespace ibl
