# Depth cameras: libfreenect (Kinect v1) and OpenNI2 (Xtion, .oni files), each built only when
# pkg-config finds it; without them the sources report that they were not built in. The library
# is the program's and its tests' only: it is not installed (its system device libraries would
# become requirements of every consumer of the installed package).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FREENECT QUIET IMPORTED_TARGET libfreenect)
  pkg_check_modules(OPENNI2 QUIET IMPORTED_TARGET libopenni2)
endif()

add_library(bodies_capture STATIC
  capture_session.cc
  depth_source.cc
  fakenect_dump.cc
  freenect_source.cc
  kinect_depth.cc
  newest_frame_buffer.cc
  openni2_source.cc)
add_library(bodies::capture ALIAS bodies_capture)
target_include_directories(bodies_capture PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bodies_capture PUBLIC bodies::io)
bodies_set_warnings(bodies_capture)
find_package(Threads REQUIRED)
target_link_libraries(bodies_capture PUBLIC Threads::Threads)
if(FREENECT_FOUND)
  target_compile_definitions(bodies_capture PRIVATE BODIES_HAVE_FREENECT)
  target_link_libraries(bodies_capture PRIVATE PkgConfig::FREENECT)
  # The fake device of libfreenect-bin, which the tests put first on LD_LIBRARY_PATH.
  pkg_get_variable(FREENECT_LIBDIR libfreenect libdir)
  if(EXISTS "${FREENECT_LIBDIR}/fakenect/libfreenect.so.0.5")
    set(BODIES_FAKENECT_DIR "${FREENECT_LIBDIR}/fakenect" CACHE INTERNAL "fakenect library folder")
  endif()
  message(STATUS "bodies: libfreenect ${FREENECT_VERSION}: `bodies capture --device kinect`")
else()
  message(STATUS "bodies: no libfreenect (libfreenect-dev): Kinect capture not built")
endif()
if(OPENNI2_FOUND)
  target_compile_definitions(bodies_capture PRIVATE BODIES_HAVE_OPENNI2)
  target_link_libraries(bodies_capture PRIVATE PkgConfig::OPENNI2)
  message(STATUS "bodies: OpenNI2 ${OPENNI2_VERSION}: `bodies capture --device openni2|FILE.oni`")
else()
  message(STATUS "bodies: no OpenNI2 (libopenni2-dev): OpenNI2 capture not built")
endif()

bodies_test(capture_test
  SOURCES
    capture_session_test.cc
    fakenect_dump_test.cc
    kinect_depth_test.cc
    newest_frame_buffer_test.cc
  DEPS bodies::capture)
