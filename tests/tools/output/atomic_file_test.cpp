// Tests of tools/output/atomic_file: all files appear together or none does.
#include "tools/output/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace ftasim::output {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ftasim_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesEveryFileAndLeavesNoTemporaries) {
  const fs::path d = fresh_dir("ok");
  write_files_atomically({{(d / "a.txt").string(), "alpha"}, {(d / "sub" / "b.txt").string(), "beta"}});
  EXPECT_EQ(slurp(d / "a.txt"), "alpha");
  EXPECT_EQ(slurp(d / "sub" / "b.txt"), "beta");
  int entries = 0;
  for (const auto& e : fs::recursive_directory_iterator(d)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 2);
  // Overwrites replace the old contents whole.
  write_files_atomically({{(d / "a.txt").string(), "gamma"}});
  EXPECT_EQ(slurp(d / "a.txt"), "gamma");
  fs::remove_all(d);
}

TEST(AtomicFile, AFailureLeavesTheEarlierFilesUntouched) {
  const fs::path d = fresh_dir("fail");
  fs::create_directories(d);
  write_files_atomically({{(d / "a.txt").string(), "old"}});
  // A folder where the second file should go makes its write fail: the first must not be replaced.
  fs::create_directories(d / "blocked.txt");
  EXPECT_THROW(write_files_atomically({{(d / "a.txt").string(), "new"}, {(d / "blocked.txt").string(), "x"}}),
               std::runtime_error);
  EXPECT_EQ(slurp(d / "a.txt"), "old");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);  // no temporaries left behind
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::output
