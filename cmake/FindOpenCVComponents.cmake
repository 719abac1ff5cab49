# Finds the three OpenCV 4 modules bodies uses (core, imgproc, imgcodecs) from Debian's per-module
# packages (libopencv-{core,imgproc,imgcodecs}-dev). Debian ships OpenCVConfig.cmake only in the
# libopencv-dev meta-package, which also pulls in viz (VTK), highgui (Qt/GTK), dnn and contrib:
# several hundred packages we do not use. Defines OpenCV::core, OpenCV::imgproc, OpenCV::imgcodecs.

find_path(OpenCVComponents_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_bodies_opencv_vars OpenCVComponents_INCLUDE_DIR)
foreach(_module core imgproc imgcodecs)
  find_library(OpenCVComponents_${_module}_LIBRARY NAMES opencv_${_module})
  list(APPEND _bodies_opencv_vars OpenCVComponents_${_module}_LIBRARY)
endforeach()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVComponents REQUIRED_VARS ${_bodies_opencv_vars})

if(OpenCVComponents_FOUND)
  foreach(_module core imgproc imgcodecs)
    if(NOT TARGET OpenCV::${_module})
      add_library(OpenCV::${_module} UNKNOWN IMPORTED)
      set_target_properties(OpenCV::${_module} PROPERTIES
        IMPORTED_LOCATION "${OpenCVComponents_${_module}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCVComponents_INCLUDE_DIR}")
    endif()
  endforeach()
  set_property(TARGET OpenCV::imgproc APPEND PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::core)
  set_property(TARGET OpenCV::imgcodecs APPEND PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::imgproc)
endif()
