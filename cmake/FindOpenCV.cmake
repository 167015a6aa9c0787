# Finds the OpenCV modules gaitlab links (core, imgproc, imgcodecs, videoio) from Debian's
# per-module -dev packages, which ship no OpenCVConfig.cmake. Only these four modules are offered: Debian
# builds OpenCV's GUI module against Qt, and gaitlab must stay Qt-free.
# Provides OpenCV::<module> imported targets and OpenCV_FOUND.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(OpenCV_LIBS "")
set(_gaitlab_opencv_modules core imgproc imgcodecs videoio)
foreach(module IN LISTS OpenCV_FIND_COMPONENTS)
  if(NOT module IN_LIST _gaitlab_opencv_modules)
    message(FATAL_ERROR "OpenCV module '${module}' is not offered: gaitlab uses ${_gaitlab_opencv_modules} only "
                        "(the GUI module links Qt on Debian)")
  endif()
  find_library(OpenCV_${module}_LIBRARY NAMES opencv_${module})
  if(OpenCV_${module}_LIBRARY AND OpenCV_INCLUDE_DIR)
    set(OpenCV_${module}_FOUND TRUE)
    if(NOT TARGET OpenCV::${module})
      add_library(OpenCV::${module} SHARED IMPORTED)
      set_target_properties(OpenCV::${module} PROPERTIES
        IMPORTED_LOCATION "${OpenCV_${module}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIR}")
    endif()
    list(APPEND OpenCV_LIBS OpenCV::${module})
  endif()
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCV REQUIRED_VARS OpenCV_INCLUDE_DIR HANDLE_COMPONENTS)
