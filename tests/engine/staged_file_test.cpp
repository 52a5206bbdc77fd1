// Tests of engine/staged_file: a streamed output appears whole on commit and not at all without one.
#include "engine/staged_file.h"

#include "tests/scratch_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace ftasim::engine {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return ftasim::testing::scratch_folder("staged", name); }
std::string contents(const fs::path& p) { return ftasim::testing::file_contents(p); }

TEST(StagedFile, CommitPutsWhatWasWrittenInPlace) {
  const fs::path d = scratch("commit");
  const fs::path target = d / "timeseries.csv";
  std::ofstream(target) << "an older run's rows\n";
  {
    StagedFile f(target.string());
    f.write("t,x\n");
    f.write("0,1\n");
    EXPECT_EQ(contents(target), "an older run's rows\n") << "replaced before the commit";
    f.commit();
    EXPECT_THROW(f.write("more"), std::logic_error);
  }
  EXPECT_EQ(contents(target), "t,x\n0,1\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
  fs::remove_all(d);
}

TEST(StagedFile, WithoutACommitNothingIsLeft) {
  const fs::path d = scratch("uncommitted");
  {
    StagedFile f((d / "events.jsonl").string());
    f.write("{}\n");
  }
  EXPECT_TRUE(fs::is_empty(d));
  fs::remove_all(d);
}

TEST(StagedFile, AFailedCommitNamesThePathAndRemovesTheTemporaryAtOnce) {
  const fs::path d = scratch("failed");
  const fs::path target = d / "summary.json";
  fs::create_directories(target / "inside");  // a folder that holds something cannot be replaced by a file
  StagedFile f(target.string());
  f.write("{}\n");
  try {
    f.commit();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), target.string() + ": cannot rename into place: Is a directory");
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1) << "the temporary stayed";
  f.commit();  // once run, a commit does nothing
  fs::remove_all(d);
}

TEST(StagedFile, AnUnwritableFolderIsOneErrorNamingTheTarget) {
  try {
    StagedFile f("/nonexistent-folder/summary.json");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent-folder/summary.json: cannot write: No such file or directory");
  }
}

}  // namespace
}  // namespace ftasim::engine
