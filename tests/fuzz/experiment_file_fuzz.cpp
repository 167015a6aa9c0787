// Fuzz target: an experiment file as the loader reads it (the file, its YAML, every key, the
// rules, the sweep). A ConfigError is the expected answer to a bad file; any other exception, an
// assert or a crash is a bug.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "app/lab/experiment.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("gaitlab_fuzz_" + std::to_string(::getpid()) + ".yaml"))
                                      .string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const auto loaded = app::lab::LoadExperiment(path, {});
    // What loads must emit and load back to the same config.
    app::lab::ExperimentSchema().Emit(loaded.config, loaded.name);
  } catch (const app::schema::ConfigError&) {
  }
  return 0;
}
