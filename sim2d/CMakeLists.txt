# The engine-neutral simulation: the Limb and Plant interfaces, kinematics, dynamics, the motor
# model and the wire model it is given, gaits, the tracking task and the configs (docs/design.md §2).
# No physics engine and no motor protocol here.
add_library(sim2d STATIC
  cyclic_feedback.cpp
  dynamics.cpp
  gait.cpp
  ik_controller.cpp
  kinematics.cpp
  limb.cpp
  limb_config.cpp
  motor.cpp
  sim_config.cpp
  task_config.cpp
  tracking_env.cpp
  wire_model.cpp)
target_include_directories(sim2d PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim2d PUBLIC base Eigen3::Eigen)

# The engines: a folder each, whose target sim2d_<folder> (namespace sim2d::<folder>) keeps its
# third-party library private; then the factory over them all (sim2d/engines/, its table).
set(sim2d_engines box2d)
foreach(engine ${sim2d_engines})
  add_subdirectory(${engine})
endforeach()
add_subdirectory(engines)
