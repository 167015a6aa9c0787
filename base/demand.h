#pragma once
/// GAITLAB_DEMAND(condition): a programmer's invariant, checked in every build type (STYLE §5, as
/// Drake's DRAKE_DEMAND). When the condition is false it prints the condition, the file, the line
/// and the function to stderr and aborts. It never compiles out: unlike assert(), it does not
/// depend on NDEBUG, so a MinSizeRel build keeps every check. Bad input from a user or the world
/// is not a demand: it throws, naming what was expected (docs/design.md §12).
///
///     GAITLAB_DEMAND(joint >= 0 && joint < kNumJoints);
///     GAITLAB_DEMAND(!done_ && "Step after the attempt ended: call Reset or ContinueNextCycle");

namespace base::internal {

/// Prints the failed demand and aborts. Out of line and noreturn, as glibc's __assert_fail, so that
/// a demand costs its caller a test and a cold call, exactly as the assert it replaced did.
[[noreturn]] void DemandFailed(const char* condition, const char* file, unsigned int line,
                               const char* function) noexcept;

}  // namespace base::internal

#define GAITLAB_DEMAND(condition)                                       \
  (static_cast<bool>(condition)                                         \
       ? void(0)                                                        \
       : ::base::internal::DemandFailed(#condition, __FILE__, __LINE__, \
                                        __extension__ __PRETTY_FUNCTION__))
