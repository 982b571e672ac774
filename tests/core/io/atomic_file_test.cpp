#include "ibl/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "ibl/error.h"

namespace fs = std::filesystem;

namespace {

fs::path output_folder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(IBL_TEST_OUTPUT_DIR) / "atomic_file" / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void touch(const fs::path& p, const std::string& text = "x") {
  std::ofstream(p) << text;
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// The PID of a process that has ended and been reaped: surely dead (until reused, which the
// kernel does only after cycling through pid_max).
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

}  // namespace

// What a SIGKILLed writer leaves (its hidden temporary) is removed by the next writer of the
// same destination; a live writer's temporary, other destinations' temporaries, backups and
// names that only look alike stay.
TEST(AtomicFile, NextWriterRemovesTheTemporariesOfKilledWriters) {
  const fs::path dir = output_folder();
  const std::string dead = std::to_string(dead_pid());
  const std::string live = std::to_string(::getppid());
  const std::string stale = ".diffuse.tmp-" + dead + "-0-9596df17.exr";
  const std::set<std::string> kept = {
      ".diffuse.tmp-" + live + "-0-9596df17.exr",   // a writer still running
      ".phong_64.tmp-" + dead + "-0-9596df17.exr",  // another destination's
      ".diffuse.old-" + dead + "-0-9596df17.exr",   // a set's backup: possibly the user's data
      ".diffuse.tmp-" + dead + "-0-9596df17.hdr",   // another extension
      ".diffuse.tmp-" + dead + "-x-9596df17.exr",   // not the pattern
      ".diffuse.tmp-" + dead + "-0-XYZ.exr",
      "diffuse.tmp-" + dead + "-0-9596df17.exr",    // not hidden
      "users_notes.txt"};
  touch(dir / stale);
  for (const std::string& n : kept) touch(dir / n);
  // A directory of the stale pattern is not a file to remove.
  const std::string folder = ".diffuse.tmp-" + dead + "-1-abc.exr";
  fs::create_directory(dir / folder);
  {
    ibl::AtomicFile f((dir / "diffuse.exr").string(), false);
    f.write("new", 3);
    f.commit();
  }
  std::set<std::string> expected = kept;
  expected.insert(folder);
  expected.insert("diffuse.exr");
  EXPECT_EQ(listing(dir), expected);
}

// Uncommitted, the temporary is removed; committed without overwrite, an existing file is
// refused and left as it was.
TEST(AtomicFile, NeverReplacesWithoutOverwrite) {
  const fs::path dir = output_folder();
  touch(dir / "out.json", "mine");
  EXPECT_THROW(ibl::AtomicFile((dir / "out.json").string(), false), ibl::Error);
  {
    ibl::AtomicFile f((dir / "new.json").string(), false);
    f.write("abc", 3);
    EXPECT_TRUE(fs::exists(f.temporary_path()));
  }
  EXPECT_EQ(listing(dir), std::set<std::string>{"out.json"});
  std::ifstream in(dir / "out.json");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "mine");
}
