// An OpenImageIO I/O proxy that writes to an AtomicFile's descriptor and checks every write.
//
// OpenImageIO's own file writers do not all report a failed write: its PNG writer, for one,
// finishes "successfully" on a full disk and leaves a truncated file (measured with a 384 KB
// tmpfs: `ibl render` printed "wrote r.png" for 8 KB of a 29 KB file). Giving each writer this
// proxy instead of a file name (ImageOutput::set_ioproxy, supported by the EXR, HDR and PNG
// writers of OpenImageIO 2.4) puts every byte through pwrite(2), whose failures the proxy
// records, so the caller can refuse the file after close() even if the writer did not notice.
#pragma once

#include <OpenImageIO/filesystem.h>

#include <cstdint>
#include <string>

namespace ibl {

class FdWriteProxy : public OIIO::Filesystem::IOProxy {
 public:
  // `fd` stays owned by the caller; `name` is what errors name.
  FdWriteProxy(int fd, const std::string& name);

  const char* proxytype() const override { return "ibl-fd"; }
  void close() override { m_mode = Closed; }
  bool seek(int64_t offset) override;
  size_t write(const void* buf, size_t size) override;
  size_t pwrite(const void* buf, size_t size, int64_t offset) override;
  size_t read(void* buf, size_t size) override;
  size_t pread(void* buf, size_t size, int64_t offset) override;
  size_t size() const override { return static_cast<size_t>(end_); }

  // The first failure's reason (empty if every write completed).
  const std::string& failure() const { return failure_; }

 private:
  int fd_;
  int64_t end_ = 0;  // one past the last byte written
  std::string failure_;
};

}  // namespace ibl
