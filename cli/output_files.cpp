#include "output_files.h"

#include <filesystem>

#include "ibl/atomic_file.h"

namespace fs = std::filesystem;

namespace ibl_cli {

void refuse_existing(const std::vector<std::string>& paths, bool force) {
  if (force) return;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!path.empty() && fs::exists(path, ec)) {
      throw ibl::Error(ibl::ErrorCode::kFileExists, "'" + path + "' exists (use --force to replace)");
    }
  }
}

void write_text_output(const std::string& path, const std::string& text, bool force) {
  with_force_hint([&] { ibl::write_file_atomically(path, text, force); });
}

}  // namespace ibl_cli
