# The `gaitlab` Python module (docs/design.md §14): build/python/gaitlab/ holds the package's
# __init__.py and the extension _core, so `PYTHONPATH=build/python python3 -c "import gaitlab"`.
# The extension wraps app_lab's experiment loading and evaluation, sim2d's TrackingEnv, agent's Dqn
# and render's frame: it links the libraries the gaitlab binary links, compiled once.

# Debian's numpy and torch belong to the system interpreter: a pyenv or conda python3 earlier in
# PATH would build a module they cannot load. -DPython3_EXECUTABLE=... chooses another one.
# The tests run with the same interpreter (tests/CMakeLists.txt).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the module")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 REQUIRED CONFIG)

# The libraries end up in a shared object: position-independent code.
set_target_properties(base sim2d sim2d_box2d sim2d_engines agent render hw app_schema app_live
  app_lab PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/gaitlab)
set(package_files)
foreach(file __init__.py tune.py)  # tune.py: gaitlab tune's study loop on Optuna
  add_custom_command(OUTPUT ${package_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/gaitlab/${file}
      ${package_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gaitlab/${file})
  list(APPEND package_files ${package_dir}/${file})
endforeach()

# NO_EXTRAS: no link-time optimisation, so the module runs the code the gaitlab binary runs.
pybind11_add_module(python MODULE NO_EXTRAS module.cpp ${package_files})
set_target_properties(python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_compile_definitions(python PRIVATE GAITLAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(python PRIVATE app_lab yaml-cpp nlohmann_json::nlohmann_json)
