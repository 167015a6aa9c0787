cmake_minimum_required(VERSION 3.25)
project(gaitlab VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# Release and RelWithDebInfo leave NDEBUG undefined, as the numbers were measured with (third-party
# headers' asserts, Box2D's inline b2Assert among them, change the code generated around them).
# gaitlab's own checks do not depend on it: GAITLAB_DEMAND (base/demand.h) aborts with file and line
# in every build type, MinSizeRel's NDEBUG included (STYLE §5).
# Eigen's own bounds checks are off outside Debug, they cost more than they catch in the hot loop.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DEIGEN_NO_DEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g -DEIGEN_NO_DEBUG")

# The build is for the machine it runs on (the README builds, then trains, on the user's machine):
# -march=native lets Eigen and the agent's kernels use its vector units (AVX-512 and FMA on the
# project's EPYC, where training spent 37 % of its time in Eigen's 4-lane SSE2 kernel without it).
# GAITLAB_PORTABLE builds for the compiler's default target instead (x86-64: SSE2), for binaries
# that must run on other machines. Numbers are bit-identical run to run on one machine either way;
# across machines whose flags differ (FMA or not, vector width) the last bits differ, and training
# trajectories diverge from there.
option(GAITLAB_PORTABLE
  "Build for the compiler's default target instead of this machine (-march=native)" OFF)
if(NOT GAITLAB_PORTABLE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native GAITLAB_HAVE_MARCH_NATIVE)
  if(NOT GAITLAB_HAVE_MARCH_NATIVE)
    message(FATAL_ERROR "${CMAKE_CXX_COMPILER} does not take -march=native: configure with "
      "-DGAITLAB_PORTABLE=ON")
  endif()
  add_compile_options(-march=native)
  # GCC 12's own AVX-512 headers warn "'__Y' may be used uninitialized" wherever Eigen reduces a
  # 512-bit packet: a false positive on their deliberately undefined operands (GCC bug 105593).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

option(GAITLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GAITLAB_BENCHMARKS "Build the Google Benchmark executables under tests/bench" ON)
option(GAITLAB_WERROR "Treat warnings as errors" OFF)
# A sanitized extension would need the sanitizer's runtime preloaded into python3: off there.
if(GAITLAB_SANITIZE)
  set(python_default OFF)
else()
  set(python_default ON)
endif()
option(GAITLAB_PYTHON "Build the gaitlab Python module (python/; pybind11, python3-dev)"
  ${python_default})

add_compile_options(-Wall -Wextra -Wpedantic)
# Nothing in gaitlab reads errno after a math function; with errno GCC keeps a call to libm beside
# every sqrt for a negative argument, and cannot vectorise one (agent/adam.cpp needs vsqrtps).
add_compile_options(-fno-math-errno)
if(GAITLAB_WERROR)
  add_compile_options(-Werror)
endif()
if(GAITLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian 12 packages only (see README). OpenCV comes as per-module -dev packages without
# OpenCVConfig.cmake, and the full libopencv-dev would pull the GUI module and Qt; cmake/FindOpenCV.cmake
# finds just the modules gaitlab uses.
find_package(box2d 2.4 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED MODULE COMPONENTS core imgproc imgcodecs videoio)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# cpp-httplib for --live; Debian builds it as a library with its flags in pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(httplib REQUIRED IMPORTED_TARGET cpp-httplib)
# Figures: cairo draws the PNG and the PDF (libcairo2-dev), fontconfig finds DejaVu Sans
# (fonts-dejavu-core) for every back end.
pkg_check_modules(cairo REQUIRED IMPORTED_TARGET cairo cairo-ft cairo-pdf cairo-png fontconfig)

add_subdirectory(base)
add_subdirectory(sim2d)
add_subdirectory(agent)
add_subdirectory(render)
add_subdirectory(hw)
add_subdirectory(app)
if(GAITLAB_PYTHON)
  add_subdirectory(python)
  # gaitlab tune runs its study loop (python/gaitlab/tune.py) in the module's interpreter.
  set_source_files_properties(app/tune_command.cpp DIRECTORY app PROPERTIES COMPILE_DEFINITIONS
    "GAITLAB_PYTHON_EXECUTABLE=\"${Python3_EXECUTABLE}\";GAITLAB_PYTHON_DIR=\"${PROJECT_BINARY_DIR}/python\"")
  add_dependencies(gaitlab python)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# Precompiled headers for the app targets and the test executables (cmake/Precompiled.cmake).
include(Precompiled)
gaitlab_precompile_headers()
