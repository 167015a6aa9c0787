# The live page's server (app::live, docs/design.md §13): plain records in, HTTP out. httplib stays
# private to it. The page is compiled in: the binary serves it with nothing installed beside it.
set(live_page_cpp ${CMAKE_CURRENT_BINARY_DIR}/live_page.cpp)
add_custom_command(OUTPUT ${live_page_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/live_page.html -DOUT=${live_page_cpp}
    -DNAMESPACE=app::live -DNAME=kLivePage -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/live_page.html ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  VERBATIM)
add_library(app_live STATIC live_server.cpp ${live_page_cpp})
target_include_directories(app_live PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(app_live PRIVATE GAITLAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(app_live PUBLIC render sim2d hw PRIVATE nlohmann_json::nlohmann_json
  spdlog::spdlog Threads::Threads PkgConfig::httplib)
