# The pages gaitlab serves (app::live, docs/design.md §13): the live page of a running command and
# `gaitlab view` over finished run folders; plain records or run folders in, HTTP out. httplib and
# yaml-cpp stay private to it. The pages are compiled in, with the chart code they share
# (charts.js): the binary serves them with nothing installed beside it.
set(page_sources "")
foreach(page live_page view_page)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${page}.cpp)
  string(REPLACE "_page" "" stem ${page})
  string(SUBSTRING ${stem} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${stem} 1 -1 rest)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/${page}.html -DOUT=${out}
      -DNAMESPACE=app::live -DNAME=k${first}${rest}Page
      -DPARTS=${CMAKE_CURRENT_SOURCE_DIR}/charts.js -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${page}.html ${CMAKE_CURRENT_SOURCE_DIR}/charts.js
      ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    VERBATIM)
  list(APPEND page_sources ${out})
endforeach()
add_library(app_live STATIC live_server.cpp view_server.cpp http_guard.cpp connection_limits.cpp
  ${page_sources})
target_include_directories(app_live PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(app_live PRIVATE GAITLAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(app_live PUBLIC render sim2d hw PRIVATE base nlohmann_json::nlohmann_json
  spdlog::spdlog Threads::Threads PkgConfig::httplib yaml-cpp ${CMAKE_DL_LIBS})
