#include "app/commands.h"
namespace app {
int RunCommand(const RunOptions&) { throw UsageError("run: not built yet"); }
int EvalCommand(const EvalOptions&) { throw UsageError("eval: not built yet"); }
int CompareCommand(const CompareOptions&) { throw UsageError("compare: not built yet"); }
int EmulateCommand(const EmulateOptions&) { throw UsageError("emulate: not built yet"); }
int RealCommand(const RealOptions&) { throw UsageError("real: not built yet"); }
}
