#include "ibl/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>

#include "ibl/error.h"

namespace fs = std::filesystem;

namespace ibl {

namespace {

std::string in_quotes(const std::string& path) { return "'" + path + "'"; }

std::string reason(int err) { return std::strerror(err); }

// A hidden name beside `dest` that no other writer uses: the process id, a counter within the
// process and 32 random bits, so the name cannot be guessed ahead and planted (O_EXCL would
// refuse a planted file anyway; the random part makes that a retry, not a denial of service).
std::string hidden_name(const fs::path& dest, const char* kind) {
  static std::atomic<unsigned> counter{0};
  static thread_local std::mt19937 random{std::random_device{}()};
  std::ostringstream name;
  name << "." << dest.stem().string() << "." << kind << "-" << ::getpid() << "-" << counter++
       << "-" << std::hex << random() << dest.extension().string();
  return (dest.parent_path() / name.str()).string();
}

[[noreturn]] void refuse_existing(const std::string& path) {
  throw Error(ErrorCode::kFileExists, in_quotes(path) + ": already exists; not replacing it (ask to overwrite)");
}

// The destination as it is, without following a final symbolic link: a dangling link counts
// as an existing file (replacing it is the user's call, with overwrite).
bool exists_no_follow(const std::string& path) {
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0;
}

// Removes the temporaries of `dest` (hidden_name(dest, "tmp")) that a killed writer left: a
// SIGKILL, a crash or a power cut gives no chance to unlink them, and each can be as large as
// the output (22 MB for a 2048-wide map). Only names of this exact pattern, regular files of
// this user, whose process no longer exists here (kill(pid, 0) fails with ESRCH). A temporary
// is never a user's data: it becomes an output only by link() or rename() to the final name,
// and after a link() it is a second name of that output. In a folder shared between machines
// a live writer's PID may look dead from here; that writer's commit then fails with an error
// (its temporary is gone), and no file is lost. Best effort: errors are ignored.
void remove_stale_temporaries(const fs::path& dest) {
  const std::string prefix = "." + dest.stem().string() + ".tmp-";
  const std::string ext = dest.extension().string();
  const fs::path folder = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  std::error_code ec;
  fs::directory_iterator it(folder, ec), end;
  for (int seen = 0; !ec && it != end && seen < 100000; it.increment(ec), ++seen) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + ext.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - ext.size(), ext.size(), ext) != 0) {
      continue;
    }
    // PID-COUNTER-HEX: digits, '-', digits, '-', hex digits.
    const std::string rest = name.substr(prefix.size(), name.size() - prefix.size() - ext.size());
    const std::size_t d1 = rest.find('-');
    const std::size_t d2 = d1 == std::string::npos ? d1 : rest.find('-', d1 + 1);
    if (d2 == std::string::npos || d1 == 0 || d1 > 9 || d2 == d1 + 1 || d2 + 1 >= rest.size() ||
        rest.find_first_not_of("0123456789") != d1 ||
        rest.find_first_not_of("0123456789", d1 + 1) != d2 ||
        rest.find_first_not_of("0123456789abcdef", d2 + 1) != std::string::npos) {
      continue;
    }
    const long pid = std::stol(rest.substr(0, d1));
    if (pid <= 0 || pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    struct stat st;
    const std::string path = it->path().string();
    if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_uid != ::geteuid()) continue;
    ::unlink(path.c_str());
  }
}

}  // namespace

AtomicFile::AtomicFile(std::string destination, bool overwrite)
    : destination_(std::move(destination)), overwrite_(overwrite) {
  if (destination_.empty()) throw Error(ErrorCode::kInvalidArgument, "an output file name is empty");
  const fs::path dest(destination_);
  if (!dest.has_filename() || dest.filename() == "." || dest.filename() == "..") {
    throw Error(ErrorCode::kInvalidArgument, in_quotes(destination_) + ": names a folder, not a file");
  }
  std::error_code ec;
  if (fs::is_directory(dest, ec)) {
    throw Error(ErrorCode::kWriteFailed, in_quotes(destination_) + ": is a folder; not replacing it");
  }
  if (!overwrite_ && exists_no_follow(destination_)) refuse_existing(destination_);
  const fs::path folder = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec)) {
    throw Error(ErrorCode::kWriteFailed,
                in_quotes(destination_) + ": the folder " + in_quotes(folder.string()) + " does not exist");
  }
  remove_stale_temporaries(dest);
  for (int attempt = 0; attempt < 100; ++attempt) {
    temporary_ = hidden_name(dest, "tmp");
    fd_ = ::open(temporary_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd_ >= 0) return;
    if (errno != EEXIST) break;
  }
  const int err = errno;
  temporary_.clear();
  throw Error(ErrorCode::kWriteFailed, in_quotes(destination_) + ": cannot create a file in " +
                                           in_quotes(folder.string()) + " (" + reason(err) + ")");
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temporary_.empty()) ::unlink(temporary_.c_str());
}

void AtomicFile::fail(const std::string& what) const {
  throw Error(ErrorCode::kWriteFailed, in_quotes(destination_) + ": " + what);
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (fd_ < 0) fail("written to after it was closed");
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("writing failed (" + reason(errno) + ")");
    }
    if (n == 0) fail("writing failed (the system wrote nothing)");
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::close_temporary() {
  if (fd_ < 0) return;
  const int fd = fd_;
  fd_ = -1;
  // fdatasync makes a late error (delayed allocation on a full disk, NFS) visible here, and
  // the file's data durable before the rename that publishes it (the usual write-then-rename
  // protocol: without it a crash could leave the new name pointing at an empty file).
  if (::fdatasync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    const int err = errno;
    ::close(fd);
    fail("writing failed (" + reason(err) + ")");
  }
  if (::close(fd) != 0 && errno != EINTR) fail("closing failed (" + reason(errno) + ")");
}

void AtomicFile::commit() { commit_into_set(false); }

void AtomicFile::commit_into_set(bool backup) {
  if (committed_) return;
  auto discard = [&] {
    ::unlink(temporary_.c_str());
    temporary_.clear();
  };
  try {
    close_temporary();
  } catch (...) {
    discard();
    throw;
  }
  auto fail_move = [&](const std::string& why) {
    discard();
    fail("cannot move the finished file in place (" + why + ")");
  };
  if (overwrite_) {
    existed_ = exists_no_follow(destination_);
    if (backup && existed_) {
      const std::string name = hidden_name(fs::path(destination_), "old");
      // Without hard links there is no cheap backup; the set then cannot restore this file.
      if (::link(destination_.c_str(), name.c_str()) == 0) backup_ = name;
    }
    if (::rename(temporary_.c_str(), destination_.c_str()) != 0) {
      const int err = errno;
      if (!backup_.empty()) ::unlink(backup_.c_str());
      backup_.clear();
      fail_move(reason(err));
    }
    committed_ = true;
    return;
  }
  if (::link(temporary_.c_str(), destination_.c_str()) == 0) {
    ::unlink(temporary_.c_str());
    committed_ = true;
    return;
  }
  const int err = errno;
  if (err == EEXIST) {
    discard();
    refuse_existing(destination_);
  }
  // File systems without hard links (EPERM, ENOTSUP on some FUSE and FAT mounts): a checked
  // rename, which leaves a short window but never replaces a file seen to exist.
  if (exists_no_follow(destination_)) {
    discard();
    refuse_existing(destination_);
  }
  if (::rename(temporary_.c_str(), destination_.c_str()) != 0) {
    fail_move(reason(err) + "; " + reason(errno));
  }
  committed_ = true;
}

AtomicFileSet::~AtomicFileSet() = default;

AtomicFile& AtomicFileSet::add(const std::string& destination) { return add(destination, overwrite_); }

AtomicFile& AtomicFileSet::add(const std::string& destination, bool overwrite) {
  for (const auto& f : files_) {
    std::error_code ec;
    if (f->destination() == destination || fs::weakly_canonical(f->destination(), ec) ==
                                               fs::weakly_canonical(destination, ec)) {
      throw Error(ErrorCode::kInvalidArgument,
                  in_quotes(destination) + ": listed twice among the outputs of one command");
    }
  }
  files_.push_back(std::make_unique<AtomicFile>(destination, overwrite));
  return *files_.back();
}

void AtomicFileSet::commit() {
  // Every temporary is closed (and so known complete) before the first file moves in place.
  for (const auto& f : files_) f->close_temporary();
  std::size_t done = 0;
  try {
    for (; done < files_.size(); ++done) files_[done]->commit_into_set(true);
  } catch (...) {
    // Take back what was moved: a new file goes, a replaced one comes back from its backup.
    for (std::size_t i = 0; i < done; ++i) {
      AtomicFile& f = *files_[i];
      if (!f.backup_.empty()) {
        ::rename(f.backup_.c_str(), f.destination_.c_str());
      } else if (!f.existed_) {
        ::unlink(f.destination_.c_str());
      }
      f.backup_.clear();
    }
    throw;
  }
  for (const auto& f : files_) {
    if (!f->backup_.empty()) ::unlink(f->backup_.c_str());
    f->backup_.clear();
  }
}

void write_file_atomically(const std::string& path, const std::string& bytes, bool overwrite) {
  AtomicFile file(path, overwrite);
  file.write(bytes.data(), bytes.size());
  file.commit();
}

}  // namespace ibl
