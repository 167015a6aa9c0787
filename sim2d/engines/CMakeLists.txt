# The one factory of plants, from `sim.engine`: links every engine's target (the list in
# sim2d/CMakeLists.txt).
list(TRANSFORM sim2d_engines PREPEND sim2d_ OUTPUT_VARIABLE engine_targets)
add_library(sim2d_engines STATIC engines.cpp)
target_link_libraries(sim2d_engines PUBLIC sim2d PRIVATE ${engine_targets})
