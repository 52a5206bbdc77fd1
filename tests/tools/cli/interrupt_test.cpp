// Tests of tools/cli/interrupt: a caught signal becomes Interrupted at the next check point, held signals wait.
#include "tools/cli/interrupt.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>

namespace ftasim::cli {
namespace {

// Each case runs in a child process (a death test): the flag is process-wide and stays set.
int check_point_exit_code(int signal_number) {
  catch_interrupts();
  std::raise(signal_number);  // handled: the process goes on
  try {
    stop_if_interrupted();
  } catch (const Interrupted& e) {
    return e.exit_code();
  }
  return 0;
}

TEST(Interrupt, ACaughtSignalStopsAtTheNextCheckPoint) {
  EXPECT_EXIT(std::exit(check_point_exit_code(SIGINT)), ::testing::ExitedWithCode(130), "");
  EXPECT_EXIT(std::exit(check_point_exit_code(SIGTERM)), ::testing::ExitedWithCode(143), "");
  EXPECT_EXIT(std::exit(check_point_exit_code(SIGHUP)), ::testing::ExitedWithCode(129), "");
}

TEST(Interrupt, TheFirstSignalCountsAndItsNameIsInTheMessage) {
  EXPECT_EXIT(
      {
        catch_interrupts();
        std::raise(SIGTERM);
        std::raise(SIGINT);
        try {
          stop_if_interrupted();
        } catch (const Interrupted& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(e.exit_code());
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(143), "interrupted by SIGTERM");
}

TEST(Interrupt, HeldSignalsArriveWhenReleased) {
  EXPECT_EXIT(
      {
        catch_interrupts();
        {
          const InterruptsHeld held;
          std::raise(SIGINT);
          if (interrupt_signal() != 0) std::exit(1);  // it must wait while held
        }
        std::exit(interrupt_signal() == SIGINT ? 7 : 2);
      },
      ::testing::ExitedWithCode(7), "");
}

TEST(Interrupt, NoSignalNoStop) { EXPECT_NO_THROW(stop_if_interrupted()); }

}  // namespace
}  // namespace ftasim::cli
