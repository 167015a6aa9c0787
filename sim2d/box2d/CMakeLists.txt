# The Box2D plant (`sim.engine: box2d`); Box2D stays private to this target.
add_library(sim2d_box2d STATIC sim_limb.cpp)
target_link_libraries(sim2d_box2d PUBLIC sim2d PRIVATE box2d::box2d)
