# The one factory of plants, from `sim.engine`: links every engine's target.
add_library(sim2d_engines STATIC engines.cpp)
target_link_libraries(sim2d_engines PUBLIC sim2d PRIVATE sim2d_box2d)
