# app/: libraries that wire the modules together, and the gaitlab command line on top of them
# (docs/design.md §2). Each folder is one target; each source compiles once, and the Python module,
# the app unit tests and the fuzz targets link these libraries.
add_subdirectory(schema)
add_subdirectory(live)
add_subdirectory(lab)

# The command line: main.cpp and one file per command, over app_lab.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gaitlab ${cli_sources})
# revision.h: the source's `git describe`, refreshed at every build (cmake/revision.cmake). Only
# sweep.cpp includes it, so a new commit recompiles that one file.
add_custom_target(gaitlab_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/revision.h
    -P ${PROJECT_SOURCE_DIR}/cmake/revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/revision.h)
add_dependencies(gaitlab gaitlab_revision)
target_include_directories(gaitlab PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(gaitlab PRIVATE GAITLAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(gaitlab PRIVATE app_lab app_live app_schema CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json Threads::Threads)
