# Finds the OpenCV modules gaitlab links (core, imgproc, imgcodecs, videoio) from Debian's
# per-module -dev packages, which ship no OpenCVConfig.cmake. highgui is deliberately not offered:
# Debian builds it against Qt5 and gaitlab must stay Qt-free.
# Provides OpenCV::<module> imported targets and OpenCV_FOUND.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(OpenCV_LIBS "")
foreach(module IN LISTS OpenCV_FIND_COMPONENTS)
  if(module STREQUAL "highgui")
    message(FATAL_ERROR "opencv_highgui links Qt5 on Debian: gaitlab never uses it")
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
