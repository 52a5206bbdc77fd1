// Tests of tools/cli/thread_count: the --threads rule shared by run and bench.
#include "tools/cli/thread_count.h"

#include <thread>

#include <gtest/gtest.h>

namespace ftasim::cli {
namespace {

TEST(ThreadCount, DecimalDigitsFromOneTo256) {
  EXPECT_EQ(parse_thread_count("1"), 1);
  EXPECT_EQ(parse_thread_count("02"), 2);
  EXPECT_EQ(parse_thread_count("256"), 256);
  for (const char* bad : {"0", "257", "-1", "+2", "0x2", "2.0", "1e1", "", " 2", "2 ", "99999", "abc"})
    EXPECT_FALSE(parse_thread_count(bad).has_value()) << '"' << bad << '"';
  EXPECT_EQ(thread_count_error("0"), "expected an integer from 1 to 256, got \"0\"");
}

TEST(ThreadCount, TheDefaultIsEveryCore) {
  EXPECT_EQ(default_thread_count(), std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
}

}  // namespace
}  // namespace ftasim::cli
