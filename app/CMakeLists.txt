file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The live page (--live) is compiled in: the binary serves it with nothing installed beside it.
set(live_page_cpp ${CMAKE_CURRENT_BINARY_DIR}/live_page.cpp)
add_custom_command(OUTPUT ${live_page_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/live_page.html -DOUT=${live_page_cpp}
    -DNAME=kLivePage -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/live_page.html ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  VERBATIM)
add_executable(gaitlab ${app_sources} ${live_page_cpp})
target_include_directories(gaitlab PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
# revision.h: the source's `git describe`, refreshed at every build (cmake/revision.cmake).
add_custom_target(gaitlab_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/revision.h
    -P ${PROJECT_SOURCE_DIR}/cmake/revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/revision.h)
add_dependencies(gaitlab gaitlab_revision)
target_compile_definitions(gaitlab PRIVATE GAITLAB_VERSION="${PROJECT_VERSION}"
  GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gaitlab PRIVATE sim2d agent render hw yaml-cpp CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json Threads::Threads PkgConfig::httplib)
