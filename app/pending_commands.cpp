#include "app/commands.h"
namespace app {

int CompareCommand(const CompareOptions&) {
  throw UsageError("compare: not built yet");
}
int EmulateCommand(const EmulateOptions&) {
  throw UsageError("emulate: not built yet");
}
int RealCommand(const RealOptions&) {
  throw UsageError("real: not built yet");
}
}  // namespace app
#include "app/sweep.h"
namespace app {
int RunSweep(const Experiment<ExperimentConfig>&, const RunOptions&) {
  throw UsageError("sweep: not built yet");
}
ControllerStep IkControllerStep(const ExperimentConfig&) {
  throw UsageError("ik: not built yet");
}
}  // namespace app
