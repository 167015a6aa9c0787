include(GoogleTest)

# One test executable per module, tests/<module>/*_test.cpp, linked against that module only, so the
# test binaries mirror the dependency graph (agent's tests never link Box2D).
foreach(module base sim2d agent render hw)
  file(GLOB ${module}_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(${module}_tests)
    add_executable(${module}_tests ${${module}_tests})
    target_include_directories(${module}_tests PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${module}_tests PRIVATE ${module} GTest::gtest_main)
    target_compile_definitions(${module}_tests PRIVATE
      GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GAITLAB_BIN="$<TARGET_FILE:gaitlab>")
    if(module STREQUAL hw)
      # hw's tests run control loops and emulated motors on the wall clock: RUN_SERIAL keeps the
      # rest of the suite off the CPU meanwhile (on a 2-vCPU VM, busy neighbours starve even
      # SCHED_FIFO threads, and a 10 ms loop then reads the lost CPU as lost replies).
      gtest_discover_tests(hw_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS hw RUN_SERIAL TRUE)
    else()
      gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
    endif()
  endif()
endforeach()
# sim2d's tests hold the engine-neutral code, the Box2D plant and the factory over the engines;
# hw's link no engine (their limb is the test plant, tests/sim2d/joint_plant.h).
target_link_libraries(sim2d_tests PRIVATE sim2d_box2d sim2d_engines)
# GAITLAB_DEMAND's test is compiled as a MinSizeRel build compiles every file: with NDEBUG.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/base/demand_test.cpp PROPERTIES
  COMPILE_DEFINITIONS NDEBUG)
if(TARGET render_tests)
  # The video test reads rollout.mp4 back with cv::VideoCapture; figures are read back and compared.
  target_link_libraries(render_tests PRIVATE OpenCV::core OpenCV::imgproc OpenCV::imgcodecs
    OpenCV::videoio)
endif()

# End-to-end tests run the real gaitlab binary.
file(GLOB app_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*_test.cpp)
if(app_tests)
  add_executable(app_tests ${app_tests})
  target_include_directories(app_tests PRIVATE ${PROJECT_SOURCE_DIR})
  # hw decodes the frame logs the real-limb tests read.
  target_link_libraries(app_tests PRIVATE hw GTest::gtest_main nlohmann_json::nlohmann_json
    yaml-cpp)
  # The live page's tests: an HTTP client, and the browser's screenshots read back.
  target_link_libraries(app_tests PRIVATE PkgConfig::httplib OpenCV::core OpenCV::imgproc
    OpenCV::imgcodecs)
  add_dependencies(app_tests gaitlab)
  target_compile_definitions(app_tests PRIVATE
    GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GAITLAB_BIN="$<TARGET_FILE:gaitlab>")
  # The tests that drive `gaitlab real` through the emulator on the wall clock run alone, as hw's do.
  set(wall_clock_tests "Real.*:RealRunTest.*:Live.RealLimb*:Adversary.*Real*")
  gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${wall_clock_tests}"
    PROPERTIES LABELS app)
  gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${wall_clock_tests}"
    PROPERTIES LABELS app RUN_SERIAL TRUE)
endif()

if(GAITLAB_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # tests/bench/<module>_bench.cpp -> <module>_bench
  file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(bench ${benches})
    get_filename_component(name ${bench} NAME_WE)
    string(REPLACE "_bench" "" module ${name})
    add_executable(${name} ${bench})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${module} benchmark::benchmark_main)
  endforeach()
  # The Box2D limb on the motors' wire, as training builds it.
  target_link_libraries(sim2d_bench PRIVATE sim2d_box2d hw)
endif()

# Unit tests of app's experiment-file machinery: the schema (app_schema) and the experiment's keys
# (app_lab).
file(GLOB app_unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app_unit/*_test.cpp)
if(app_unit_tests)
  add_executable(app_unit_tests ${app_unit_tests})
  target_include_directories(app_unit_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(app_unit_tests PRIVATE app_lab yaml-cpp GTest::gtest_main)
  target_compile_definitions(app_unit_tests PRIVATE GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(app_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS app_unit)
endif()

# Fuzz targets (tests/fuzz/*_fuzz.cpp): LLVMFuzzerTestOneInput functions. By default each is linked
# with tests/fuzz/driver.cpp, a seeded mutation driver whose short run is a test; with
# -DGAITLAB_FUZZ=ON and clang they are libFuzzer binaries instead, for long coverage-guided runs.
option(GAITLAB_FUZZ "Build the fuzz targets as libFuzzer binaries (clang)" OFF)
set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
if(NOT GAITLAB_FUZZ)
  # One driver for every target, compiled once.
  add_library(fuzz_driver OBJECT ${fuzz_dir}/driver.cpp)
endif()
function(gaitlab_fuzz_target name)
  cmake_parse_arguments(F "" "ITERATIONS" "LIBS;CORPUS;ARGS" ${ARGN})
  if(GAITLAB_FUZZ)
    add_executable(fuzz_${name} ${fuzz_dir}/${name}_fuzz.cpp)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(fuzz_${name} ${fuzz_dir}/${name}_fuzz.cpp $<TARGET_OBJECTS:fuzz_driver>)
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  if(NOT GAITLAB_FUZZ)
    add_test(NAME Fuzz.${name} COMMAND fuzz_${name} --iterations ${F_ITERATIONS} --seed 1 ${F_ARGS}
      ${F_CORPUS})
    set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz)
  endif()
endfunction()
gaitlab_fuzz_target(experiment_file ITERATIONS 10000 LIBS app_lab
  ARGS --max-bytes 8192 --dict ${fuzz_dir}/corpus/yaml.dict
  CORPUS ${PROJECT_SOURCE_DIR}/experiments ${PROJECT_SOURCE_DIR}/tests/app_unit/fixtures)
gaitlab_fuzz_target(checkpoint ITERATIONS 2000 LIBS agent
  CORPUS ${PROJECT_SOURCE_DIR}/assets/reference_run/policy.ckpt)
gaitlab_fuzz_target(cannelloni ITERATIONS 200000 LIBS hw CORPUS ${fuzz_dir}/corpus/cannelloni)
gaitlab_fuzz_target(mit_frame ITERATIONS 200000 LIBS hw CORPUS ${fuzz_dir}/corpus/mit)

# The Python module's tests (tests/python/*_test.py), one CTest test per file, with the module's
# interpreter; parts that need gymnasium or torch skip themselves when those are absent.
if(TARGET python)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/*_test.py)
  foreach(test ${python_tests})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME Python.${name} COMMAND ${Python3_EXECUTABLE} -m unittest -v ${name}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${name} PROPERTIES LABELS python ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;GAITLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR};GAITLAB_BIN=$<TARGET_FILE:gaitlab>")
  endforeach()

  # gaitlab tune's workers on one PostgreSQL study: a private server for the suite's run, started
  # and stopped around the tests that need it (tests/tune_postgres.sh; 127.0.0.1 only). Its folder
  # is under /tmp, where the postgres user it runs as (as root) can reach it, one per build folder.
  string(MD5 build_tag "${PROJECT_BINARY_DIR}")
  string(SUBSTRING ${build_tag} 0 8 build_tag)
  set(postgres_dir /tmp/gaitlab-tune-postgres-${build_tag})
  add_test(NAME TunePostgres.start
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tune_postgres.sh start ${postgres_dir})
  add_test(NAME TunePostgres.stop
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tune_postgres.sh stop ${postgres_dir})
  set_tests_properties(TunePostgres.start PROPERTIES FIXTURES_SETUP TunePostgres LABELS python)
  set_tests_properties(TunePostgres.stop PROPERTIES FIXTURES_CLEANUP TunePostgres LABELS python)
  set_tests_properties(Python.tune_postgres_test PROPERTIES FIXTURES_REQUIRED TunePostgres)
  set_property(TEST Python.tune_postgres_test APPEND PROPERTY ENVIRONMENT
    "GAITLAB_TEST_PG_DIR=${postgres_dir}")
endif()
