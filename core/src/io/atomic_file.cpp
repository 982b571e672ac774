#include "ibl/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ibl/error.h"

namespace fs = std::filesystem;

namespace ibl {

namespace {

std::string in_quotes(const std::string& path) { return "'" + path + "'"; }

// Unique per process (pid) and within it (counter): concurrent writers of one destination
// never share a temporary.
std::string temporary_name(const fs::path& dest) {
  static std::atomic<unsigned> counter{0};
  std::ostringstream name;
  name << "." << dest.stem().string() << ".tmp-" << ::getpid() << "-" << counter++
       << dest.extension().string();
  return (dest.parent_path() / name.str()).string();
}

[[noreturn]] void refuse_existing(const std::string& path) {
  throw Error(ErrorCode::kFileExists, in_quotes(path) + ": already exists; not replacing it (ask to overwrite)");
}

}  // namespace

AtomicFile::AtomicFile(std::string destination, bool overwrite)
    : destination_(std::move(destination)), overwrite_(overwrite) {
  const fs::path dest(destination_);
  std::error_code ec;
  if (!overwrite_ && fs::exists(dest, ec)) refuse_existing(destination_);
  const fs::path folder = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec)) {
    throw Error(ErrorCode::kWriteFailed,
                in_quotes(destination_) + ": the folder " + in_quotes(folder.string()) + " does not exist");
  }
  temporary_ = temporary_name(dest);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  std::error_code ignore;
  fs::remove(temporary_, ignore);
}

void AtomicFile::commit() {
  std::error_code ec;
  std::error_code ignore;
  auto fail = [&](const std::string& why) {
    fs::remove(temporary_, ignore);
    throw Error(ErrorCode::kWriteFailed, in_quotes(destination_) + ": cannot move the finished file in place (" + why + ")");
  };
  if (overwrite_) {
    fs::rename(temporary_, destination_, ec);
    if (ec) fail(ec.message());
    committed_ = true;
    return;
  }
  if (::link(temporary_.c_str(), destination_.c_str()) == 0) {
    fs::remove(temporary_, ignore);
    committed_ = true;
    return;
  }
  const int err = errno;
  if (err == EEXIST) {
    fs::remove(temporary_, ignore);
    refuse_existing(destination_);
  }
  // File systems without hard links (EPERM, ENOTSUP on some FUSE and FAT mounts): a checked
  // rename, which leaves a short window but never replaces a file seen to exist.
  if (fs::exists(destination_, ignore)) {
    fs::remove(temporary_, ignore);
    refuse_existing(destination_);
  }
  fs::rename(temporary_, destination_, ec);
  if (ec) fail(std::string(std::strerror(err)) + "; " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::string& path, const std::string& bytes, bool overwrite) {
  AtomicFile file(path, overwrite);
  {
    std::ofstream f(file.temporary_path(), std::ios::binary | std::ios::trunc);
    f << bytes;
    f.flush();
    if (!f) throw Error(ErrorCode::kWriteFailed, in_quotes(path) + ": cannot write the temporary file");
  }
  file.commit();
}

}  // namespace ibl
