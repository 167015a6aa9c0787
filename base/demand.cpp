#include "base/demand.h"

#include <cstdio>
#include <cstdlib>

namespace base::internal {

void DemandFailed(const char* condition, const char* file, unsigned int line,
                  const char* function) noexcept {
  std::fprintf(stderr, "abort: failure at %s:%u in %s: condition '%s' failed.\n", file, line,
               function, condition);
  std::fflush(stderr);
  std::abort();
}

}  // namespace base::internal
