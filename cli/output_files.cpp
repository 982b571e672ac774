#include "output_files.h"

#include <sys/stat.h>

#include "ibl/atomic_file.h"
#include "progress_bar.h"

namespace ibl_cli {

void refuse_existing(const std::vector<std::string>& paths, bool force) {
  if (force) return;
  for (const std::string& path : paths) {
    struct stat st;  // lstat: a symbolic link there, even a dangling one, is the user's file
    if (!path.empty() && ::lstat(path.c_str(), &st) == 0) {
      throw ibl::Error(ibl::ErrorCode::kFileExists, "'" + path + "' exists (use --force to replace)");
    }
  }
}

void OutputSet::add_map(const std::string& path, const ibl::EnvMap& map, const ibl::SaveOptions& options) {
  with_force_hint([&] { ibl::write_envmap(set_.add(path), map, options); });
}

void OutputSet::add_png(const std::string& path, int width, int height,
                        const std::vector<std::uint8_t>& rgb) {
  with_force_hint([&] { ibl::write_png(set_.add(path), width, height, rgb); });
}

void OutputSet::add_text(const std::string& path, const std::string& text) {
  with_force_hint([&] { set_.add(path).write(text.data(), text.size()); });
}

void OutputSet::commit() {
  // The last moment a Ctrl-C is honoured: after it the files are in place.
  throw_if_interrupted();
  with_force_hint([&] { set_.commit(); });
}

void write_text_output(const std::string& path, const std::string& text, bool force) {
  OutputSet set(force);
  set.add_text(path, text);
  set.commit();
}

}  // namespace ibl_cli
