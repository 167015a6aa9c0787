# Precompiled headers (issue 22: a clean build in at most 8 min on two cores). Parsing is most of
# gaitlab's compile time: nlohmann/json (3.4 s a file), Eigen/Core with -march=native (3.5 s),
# gtest (2.7 s), httplib (2.8 s), spdlog (1.7 s) and the std headers come again in almost every
# app and test file. Each target below parses them once, into a header of its own compiled with the
# target's own flags (no REUSE_FROM: -fPIC, -fvisibility and the defines differ between targets).
#
# Only the app targets and the test executables: sim2d, agent, hw and render compile as before, so
# their code generation cannot move (docs/design.md's byte-for-byte runs). A precompiled header
# changes what the compiler parses first, not what it generates: `gaitlab run` gives the same bytes
# (the gate of issue 22). -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON builds without them.
#
# ccache caches a file compiled with a precompiled header only with the sloppiness below (its
# manual, "Precompiled headers"); without it, it compiles those files uncached. gaitlab_pch() sets
# it on these targets' launcher when that is ccache (nothing in gaitlab uses __DATE__ or __TIME__).
set(gaitlab_pch_ccache_sloppiness pch_defines,time_macros,include_file_mtime,include_file_ctime)

set(gaitlab_pch_std <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstring> <filesystem>
  <fstream> <functional> <limits> <map> <memory> <mutex> <optional> <random> <span> <sstream>
  <stdexcept> <string> <string_view> <thread> <utility> <vector>)

# gaitlab_pch(TARGET header...): TARGET's files start with the std headers above and these.
function(gaitlab_pch target)
  if(NOT TARGET ${target})
    return()
  endif()
  target_precompile_headers(${target} PRIVATE ${gaitlab_pch_std} ${ARGN})
  get_target_property(launcher ${target} CXX_COMPILER_LAUNCHER)
  if(launcher MATCHES "ccache")
    set_property(TARGET ${target} PROPERTY CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=${gaitlab_pch_ccache_sloppiness} ${launcher})
  endif()
endfunction()

# The targets, each with the heavy headers most of its files include (directly or through
# gaitlab's headers: Eigen/Core comes with every sim2d header).
function(gaitlab_precompile_headers)
  set(json <nlohmann/json.hpp>)
  set(log <spdlog/spdlog.h>)
  set(eigen <Eigen/Core>)
  set(http <httplib.h> <regex>)
  gaitlab_pch(app_lab ${eigen} ${json} ${log} <regex>)
  gaitlab_pch(app_live ${eigen} ${json} ${log} ${http})
  # The embedded pages are one string each.
  set_source_files_properties(${PROJECT_BINARY_DIR}/app/live/live_page.cpp
    ${PROJECT_BINARY_DIR}/app/live/view_page.cpp TARGET_DIRECTORY app_live PROPERTIES
    SKIP_PRECOMPILE_HEADERS ON)
  gaitlab_pch(gaitlab ${eigen} ${json} ${log})
  # Not base_tests: its three files are small, and demand_test.cpp is compiled with NDEBUG, which
  # a header precompiled without it cannot serve.
  gaitlab_pch(sim2d_tests <gtest/gtest.h> ${eigen})
  gaitlab_pch(agent_tests <gtest/gtest.h> ${eigen})
  gaitlab_pch(hw_tests <gtest/gtest.h> ${eigen})
  gaitlab_pch(render_tests <gtest/gtest.h> <opencv2/core.hpp>)
  gaitlab_pch(app_unit_tests <gtest/gtest.h> ${eigen} ${json})
  gaitlab_pch(app_tests <gtest/gtest.h> ${eigen} ${json} ${http} <opencv2/core.hpp>)
endfunction()
