// This file is compiled with NDEBUG (tests/CMakeLists.txt), as every file of a MinSizeRel build is:
// assert() is gone here, and GAITLAB_DEMAND must still abort.
#ifndef NDEBUG
#error "demand_test.cpp must be compiled with NDEBUG"
#endif

#include "base/demand.h"

#include <cassert>

#include <gtest/gtest.h>

namespace base {
namespace {

int Positive(int x) {
  GAITLAB_DEMAND(x > 0);
  return x;
}

TEST(DemandTest, AssertIsCompiledOutHere) {
  int evaluated = 0;
  assert(++evaluated == 0);
  EXPECT_EQ(evaluated, 0) << "assert() ran: this translation unit is not an NDEBUG one";
}

TEST(DemandTest, AbortsUnderNdebugNamingConditionFileLineAndFunction) {
  EXPECT_DEATH(Positive(-1),
               "abort: failure at .*tests/base/demand_test.cpp:17 in int "
               "base::.*Positive\\(int\\): condition 'x > 0' failed\\.");
}

TEST(DemandTest, HoldsSilently) {
  EXPECT_EQ(Positive(3), 3);
}

}  // namespace
}  // namespace base
