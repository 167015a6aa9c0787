# The engine-neutral simulation: the Limb and Plant interfaces, kinematics, dynamics, the motor
# model, gaits, the tracking task and the configs (docs/design.md §2). No physics engine here.
add_library(sim2d STATIC
  dynamics.cpp
  gait.cpp
  ik_controller.cpp
  kinematics.cpp
  limb.cpp
  limb_config.cpp
  motor.cpp
  sim_config.cpp
  task_config.cpp
  tracking_env.cpp)
target_include_directories(sim2d PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim2d PUBLIC base Eigen3::Eigen)

# One folder per engine, its third-party library private to it; then the factory over them all.
add_subdirectory(box2d)
add_subdirectory(engines)
