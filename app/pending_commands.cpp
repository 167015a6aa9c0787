#include "app/commands.h"
#include "app/sweep.h"
namespace app {
int EmulateCommand(const EmulateOptions&) {
  throw UsageError("emulate: not built yet");
}
int RealCommand(const RealOptions&) {
  throw UsageError("real: not built yet");
}
ControllerStep IkControllerStep(const ExperimentConfig&) {
  throw UsageError("ik: not built yet");
}
}  // namespace app
