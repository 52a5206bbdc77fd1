// Tests of engine/demand.h: a broken invariant stops the program naming it, in every build type.
#include "engine/demand.h"

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

int checked_index(int i, int size) {
  FTASIM_DEMAND(i >= 0 && i < size, "an index within its array");
  return i;
}

TEST(Demand, AHeldInvariantPassesThrough) { EXPECT_EQ(checked_index(2, 3), 2); }

TEST(DemandDeathTest, ABrokenInvariantAbortsNamingItEvenWithNdebug) {
  // The test binaries are built in Release (NDEBUG): an assert would be compiled out here.
  EXPECT_DEATH(checked_index(3, 3), "ftasim: broken invariant: an index within its array \\(.*demand_test.cpp:[0-9]+\\)");
}

}  // namespace
}  // namespace ftasim::engine
