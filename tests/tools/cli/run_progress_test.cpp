// Tests of tools/cli/run_progress: when the line is drawn, what it says, and that it is erased.
#include "tools/cli/run_progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace ftasim::cli {
namespace {

using namespace std::chrono_literals;

std::string read_all(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  for (int c; (c = std::fgetc(f)) != EOF;) s += static_cast<char>(c);
  return s;
}

TEST(RunProgress, SaysSimulatedTimeRealTimeFactorAndTimeLeft) {
  EXPECT_EQ(RunProgress::text(15.0, 60.0, 5.0), "  t 15.0 of 60 s (25 %), 3x real time, 0:15 left");
  EXPECT_EQ(RunProgress::text(10.0, 100000.0, 2.0), "  t 10.0 of 100000 s (0 %), 5x real time, 5:33:18 left");
  EXPECT_EQ(RunProgress::text(0.0, 10.0, 0.0), "  t 0.0 of 10 s (0 %), 0x real time");
}

TEST(RunProgress, DrawsEveryIntervalInPlaceAndErasesItself) {
  std::FILE* f = std::tmpfile();
  const auto t0 = RunProgress::Clock::time_point{};
  {
    RunProgress p(60.0, f, true, t0);
    p.update_at(1.0, t0 + 1s);  // too soon
    EXPECT_EQ(read_all(f), "");
    p.update_at(6.0, t0 + 2s);
    EXPECT_EQ(read_all(f), "\r\x1b[K  t 6.0 of 60 s (10 %), 3x real time, 0:18 left");
    p.update_at(7.0, t0 + 3s);  // within the interval of the last draw
    EXPECT_TRUE(p.shown());
  }
  EXPECT_EQ(read_all(f), "\r\x1b[K  t 6.0 of 60 s (10 %), 3x real time, 0:18 left\r\x1b[K");
  std::fclose(f);
}

TEST(RunProgress, DisabledItWritesNothing) {
  std::FILE* f = std::tmpfile();
  {
    RunProgress p(60.0, f);  // a file, not a terminal
    p.update_at(30.0, RunProgress::Clock::now() + 1h);
  }
  EXPECT_EQ(read_all(f), "");
  std::fclose(f);
}

}  // namespace
}  // namespace ftasim::cli
