# What gaitlab does with an experiment, whatever the front end (app::lab): the experiment's keys,
# its simulated task, training, evaluation, the test suite, run folders, comparisons, and what a
# run hands its live page.
file(GLOB lab_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(app_lab STATIC ${lab_sources})
target_include_directories(app_lab PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(app_lab PRIVATE GAITLAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(app_lab PUBLIC app_schema app_live sim2d agent render hw
  nlohmann_json::nlohmann_json PRIVATE spdlog::spdlog yaml-cpp)
