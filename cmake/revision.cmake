# Writes OUT (a header defining GAITLAB_REVISION) from `git describe` of SRC, only when it changed,
# so a sweep's sweep.json names the revision the binary was built from (rebuilt at every build).
execute_process(COMMAND git -C "${SRC}" describe --always --dirty --abbrev=12
  OUTPUT_VARIABLE revision OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
if(failed OR revision STREQUAL "")
  set(revision "unknown (not a git checkout)")
endif()
set(text "#pragma once\n#define GAITLAB_REVISION \"${revision}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
