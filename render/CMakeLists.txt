file(GLOB render_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(render STATIC ${render_sources})
target_include_directories(render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(render PUBLIC base PRIVATE OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio
  nlohmann_json::nlohmann_json PkgConfig::cairo)
