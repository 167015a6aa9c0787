file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gaitlab ${app_sources})
target_include_directories(gaitlab PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(gaitlab PRIVATE GAITLAB_VERSION="${PROJECT_VERSION}"
  GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gaitlab PRIVATE sim2d agent render hw yaml-cpp CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json Threads::Threads)
