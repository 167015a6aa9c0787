#include "app/commands.h"
namespace app {
int EmulateCommand(const EmulateOptions&) {
  throw UsageError("emulate: not built yet");
}
int RealCommand(const RealOptions&) {
  throw UsageError("real: not built yet");
}
}  // namespace app
