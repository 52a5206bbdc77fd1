// Tests of engine/atomic_output: a commit puts the whole output in place; anything else leaves the folder as it was.
#include "engine/atomic_output.h"

#include "tests/scratch_folder.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "engine/temporary_file.h"

namespace ftasim::engine {
namespace {

namespace fs = std::filesystem;
using Kind = AtomicOutput::Kind;
using Step = AtomicOutputError::Step;

fs::path scratch(const std::string& name) { return ftasim::testing::scratch_folder("atomic", name); }
std::string contents(const fs::path& p) { return ftasim::testing::file_contents(p); }

std::size_t entries(const fs::path& d) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}

void write_through_stream(const AtomicOutput& out, const std::string& text) {
  std::FILE* f = out.open_stream();
  ASSERT_EQ(std::fwrite(text.data(), 1, text.size(), f), text.size());
  ASSERT_EQ(std::fclose(f), 0);  // the writer's stream closed: the lock stays with `out`
}

TEST(AtomicOutput, ACommitPutsTheContentInPlaceAndLeavesNoTemporary) {
  const fs::path d = scratch("commit");
  const std::string target = (d / "summary.json").string();
  {
    AtomicOutput out(target, Kind::File);
    EXPECT_EQ(out.temporary(), temporary_path_for(target));
    write_through_stream(out, "{\"status\": \"ok\"}\n");
    EXPECT_FALSE(fs::exists(target)) << "visible before the commit";
    out.commit();
    EXPECT_TRUE(out.committed());
    EXPECT_EQ(out.fd(), -1);  // the lock is given up once the file is in place
    out.commit();             // a second commit changes nothing
  }
  EXPECT_EQ(contents(target), "{\"status\": \"ok\"}\n");
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}

TEST(AtomicOutput, DestroyedWithoutACommitItLeavesNothing) {
  const fs::path d = scratch("uncommitted");
  {
    AtomicOutput file((d / "timeseries.csv").string(), Kind::File);
    write_through_stream(file, "t,x\n0,1\n");
    AtomicOutput folder((d / "frames").string(), Kind::Folder);
    std::ofstream(fs::path(folder.temporary()) / "frame_000000.png") << "png";
    EXPECT_EQ(entries(d), 2u);
  }
  EXPECT_EQ(entries(d), 0u);
  fs::remove_all(d);
}

TEST(AtomicOutput, WhileItLivesTheTemporaryIsOwnedAndNoCleanupTakesIt) {
  const fs::path d = scratch("owned");
  AtomicOutput out((d / "replay.ftr").string(), Kind::File);
  AtomicOutput folder((d / "frames").string(), Kind::Folder);
  EXPECT_EQ(remove_stale_temporaries(d.string(), {"replay.ftr", "frames"}), 0u);
  EXPECT_TRUE(fs::exists(out.temporary()));
  EXPECT_TRUE(fs::exists(folder.temporary()));
  fs::remove_all(d);
}

TEST(AtomicOutput, AFolderCommitMovesItWholeAndReplacesAnEmptyFolder) {
  const fs::path d = scratch("folder");
  const fs::path target = d / "frames";
  fs::create_directories(target);  // empty: replaced
  {
    AtomicOutput out(target.string(), Kind::Folder);
    for (const char* name : {"frame_000000.png", "frame_000001.png"}) std::ofstream(fs::path(out.temporary()) / name) << name;
    out.commit();
  }
  EXPECT_EQ(entries(target), 2u);
  EXPECT_EQ(contents(target / "frame_000001.png"), "frame_000001.png");
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}

TEST(AtomicOutput, AFolderNeverMixesWithAFolderThatHoldsFiles) {
  const fs::path d = scratch("mixed");
  const fs::path target = d / "frames";
  fs::create_directories(target);
  std::ofstream(target / "old.png") << "old";
  {
    AtomicOutput out(target.string(), Kind::Folder);
    std::ofstream(fs::path(out.temporary()) / "frame_000000.png") << "new";
    try {
      out.commit();
      FAIL() << "no error";
    } catch (const AtomicOutputError& e) {
      EXPECT_EQ(e.step(), Step::Commit);
      EXPECT_EQ(e.error(), ENOTEMPTY);
      EXPECT_EQ(std::string(e.what()), target.string() + ": cannot rename into place: Directory not empty");
    }
    EXPECT_TRUE(fs::exists(out.temporary())) << "still owned until destruction";
  }
  EXPECT_EQ(entries(target), 1u);  // the old folder as it was, the temporary gone
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}

TEST(AtomicOutput, ACommitOntoAnExistingFileReplacesIt) {
  const fs::path d = scratch("replace");
  const fs::path target = d / "events.jsonl";
  std::ofstream(target) << "the previous run's events, longer than the new ones\n";
  std::ifstream reader(target);  // a reader of the old file keeps reading the old file
  AtomicOutput out(target.string(), Kind::File);
  const int fd = out.duplicate_fd();
  ASSERT_EQ(::write(fd, "new\n", 4), 4);
  ASSERT_EQ(::close(fd), 0);
  out.commit();
  EXPECT_EQ(contents(target), "new\n");
  std::string first;
  std::getline(reader, first);
  EXPECT_EQ(first, "the previous run's events, longer than the new ones");
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}

TEST(AtomicOutput, ACommitIntoARemovedFolderIsOneErrorNamingTheTarget) {
  const fs::path d = scratch("removed");
  const fs::path sub = d / "run";
  fs::create_directories(sub);
  const std::string target = (sub / "summary.json").string();
  AtomicOutput out(target, Kind::File);
  fs::remove_all(sub);  // the temporary goes with its folder
  try {
    out.commit();
    FAIL() << "no error";
  } catch (const AtomicOutputError& e) {
    EXPECT_EQ(e.step(), Step::Commit);
    EXPECT_EQ(e.target(), target);
    EXPECT_EQ(std::string(e.what()), target + ": cannot rename into place: No such file or directory");
  }
  EXPECT_FALSE(out.committed());
  fs::remove_all(d);
}

TEST(AtomicOutput, AnUnwritableTemporaryIsOneErrorNamingTheTarget) {
  for (const Kind kind : {Kind::File, Kind::Folder}) {
    try {
      AtomicOutput out("/nonexistent-folder/x", kind);
      FAIL() << "no error";
    } catch (const AtomicOutputError& e) {
      EXPECT_EQ(e.step(), Step::Create);
      EXPECT_EQ(e.error(), ENOENT);
      EXPECT_EQ(std::string(e.what()), "/nonexistent-folder/x: cannot write: No such file or directory");
    }
  }
}

TEST(AtomicOutput, ALeftoverFolderOfThisProcessIsNeverWrittenInto) {
  const fs::path d = scratch("leftover");
  const std::string target = (d / "frames").string();
  fs::create_directories(temporary_path_for(target));
  std::ofstream(fs::path(temporary_path_for(target)) / "frame_000000.png") << "someone else's";
  try {
    AtomicOutput out(target, Kind::Folder);
    FAIL() << "no error";
  } catch (const AtomicOutputError& e) {
    EXPECT_EQ(e.step(), Step::Create);
    EXPECT_EQ(e.error(), EEXIST);
  }
  EXPECT_TRUE(fs::exists(fs::path(temporary_path_for(target)) / "frame_000000.png")) << "a failed start removed it";
  fs::remove_all(d);
}

TEST(AtomicOutput, AMoveHandsTheTemporaryOver) {
  const fs::path d = scratch("move");
  const std::string target = (d / "poster.png").string();
  {
    AtomicOutput first(target, Kind::File);
    write_through_stream(first, "png");
    AtomicOutput second(std::move(first));
    EXPECT_EQ(first.fd(), -1);  // NOLINT(bugprone-use-after-move): the moved-from owns nothing
    first.discard();            // and so removes nothing
    EXPECT_TRUE(fs::exists(second.temporary()));
    second.commit();
  }
  EXPECT_EQ(contents(target), "png");
  fs::remove_all(d);
}

TEST(AtomicOutput, ADiscardedOutputCannotBeCommitted) {
  const fs::path d = scratch("discarded");
  AtomicOutput out((d / "summary.json").string(), Kind::File);
  out.discard();
  EXPECT_EQ(entries(d), 0u);
  EXPECT_THROW(out.commit(), std::logic_error);
  EXPECT_FALSE(fs::exists(d / "summary.json"));
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::engine
