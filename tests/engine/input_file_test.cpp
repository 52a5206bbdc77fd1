// Tests of engine/input_file: regular files only, never blocking, and the size cap.
#include "engine/input_file.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>

#include <sys/stat.h>
#include <unistd.h>

namespace ftasim::engine {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ftasim_input_file_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(InputFile, ReadsARegularFileWhole) {
  const fs::path d = scratch("regular");
  std::ofstream(d / "a.yaml", std::ios::binary) << std::string("format: ftasim/1\n\0x", 19);
  std::string text;
  EXPECT_FALSE(read_regular_file((d / "a.yaml").string(), text, kMaxScenarioBytes, "a scenario file"));
  EXPECT_EQ(text, std::string("format: ftasim/1\n\0x", 19));
  fs::remove_all(d);
}

TEST(InputFile, RefusesAFifoWithoutWaitingForAWriter) {
  const fs::path d = scratch("fifo");
  const fs::path fifo = d / "pipe.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A plain open of a FIFO for reading blocks until a writer opens it: run the read apart and
  // fail rather than hang when it does not come back.
  auto done = std::async(std::launch::async, [&] {
    std::string text;
    return read_regular_file(fifo.string(), text, kMaxScenarioBytes, "a scenario file");
  });
  ASSERT_EQ(done.wait_for(std::chrono::seconds(5)), std::future_status::ready) << "blocked on the FIFO";
  const auto problem = done.get();
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->words, "is a FIFO, not a regular file");
  fs::remove_all(d);
}

TEST(InputFile, RefusesDevicesFoldersAndMissingFiles) {
  std::string text;
  for (const char* device : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
    const auto problem = read_regular_file(device, text, kMaxScenarioBytes, "a scenario file");
    ASSERT_TRUE(problem) << device;
    EXPECT_EQ(problem->words, "is a character device, not a regular file") << device;
  }
  const fs::path d = scratch("kinds");
  auto folder = read_regular_file(d.string(), text, 0, "the file");
  ASSERT_TRUE(folder);
  EXPECT_EQ(folder->words, "is a folder, not a file");
  auto missing = read_regular_file((d / "none.yaml").string(), text, 0, "the file");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->words, "cannot open file: No such file or directory");
  auto empty = read_regular_file("", text, 0, "the file");
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->words, "no file named (the name is empty)");
  fs::remove_all(d);
}

TEST(InputFile, RefusesAFileOverTheCapBeforeReadingIt) {
  const fs::path d = scratch("cap");
  const fs::path big = d / "big.csv";
  std::ofstream(big).put('x');
  fs::resize_file(big, kMaxCsvBytes + 1);  // sparse: nothing of it is read
  std::string text = "unchanged";
  const auto problem = read_regular_file(big.string(), text, kMaxCsvBytes, "a rotor-commands CSV");
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->words, "is 67108865 bytes (64.0 MiB), more than the 67108864 bytes (64.0 MiB) a rotor-commands CSV may be");
  EXPECT_EQ(text, "unchanged");
  fs::resize_file(big, kMaxCsvBytes);  // exactly the cap is fine
  EXPECT_FALSE(read_regular_file(big.string(), text, kMaxCsvBytes, "a rotor-commands CSV"));
  EXPECT_EQ(text.size(), kMaxCsvBytes);
  fs::remove_all(d);
}

TEST(InputFile, OpenGivesTheSizeAndADescriptorThatIsClosedWithIt) {
  const fs::path d = scratch("open");
  std::ofstream(d / "r.ftr") << "12345";
  int fd = -1;
  {
    InputFile f;
    ASSERT_FALSE(open_regular_file((d / "r.ftr").string(), f));
    EXPECT_EQ(f.size(), 5u);
    fd = f.fd();
    struct stat st {};
    EXPECT_EQ(::fstat(fd, &st), 0);
  }
  struct stat st {};
  EXPECT_NE(::fstat(fd, &st), 0) << "the descriptor outlived its InputFile";
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::engine
