# `cmake --install`: the bodies program, the static libraries with their headers, a CMake package
# (find_package(bodies CONFIG) gives bodies::core ... bodies::report and bodies::bodies, the
# program) and a pkg-config file (bodies.pc). Included last, once every bodies_library exists.
#
#   include/bodies/<module>/*.h          headers, included as "model/body_model.h"
#   lib/libbodies_<module>.a
#   lib/cmake/bodies/                    bodiesConfig.cmake, its version, targets, and
#                                        FindOpenCVComponents.cmake (Debian ships OpenCV per module)
#   lib/pkgconfig/bodies.pc
#   share/doc/bodies/LICENSE

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BODIES_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/bodies")
get_property(bodies_modules GLOBAL PROPERTY BODIES_LIBRARIES)

set(bodies_library_targets "")
foreach(module IN LISTS bodies_modules)
  list(APPEND bodies_library_targets bodies_${module})
  # Test support that sits beside the sources it tests is not part of the interface.
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/src/${module}/"
          DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/bodies/${module}"
          FILES_MATCHING PATTERN "*.h"
          PATTERN "*_test*.h" EXCLUDE
          PATTERN "term_checks.h" EXCLUDE
          PATTERN "test_scenes.h" EXCLUDE
          PATTERN "viewer" EXCLUDE)
endforeach()

set_target_properties(bodies PROPERTIES EXPORT_NAME bodies)
install(TARGETS bodies ${bodies_library_targets}
        EXPORT bodiesTargets
        RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(EXPORT bodiesTargets NAMESPACE bodies:: DESTINATION "${BODIES_INSTALL_CMAKEDIR}")

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/bodiesConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/bodiesConfig.cmake"
                              INSTALL_DESTINATION "${BODIES_INSTALL_CMAKEDIR}")
# 0.x: no compatibility promise between minor versions yet.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/bodiesConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/bodiesConfig.cmake"
              "${PROJECT_BINARY_DIR}/bodiesConfigVersion.cmake"
              "${PROJECT_SOURCE_DIR}/cmake/FindOpenCVComponents.cmake"
        DESTINATION "${BODIES_INSTALL_CMAKEDIR}")

# bodies.pc: prefix relative to the file, so that `cmake --install --prefix DIR` needs no
# reconfigure. Static libraries: Libs lists every module, dependents first, and what they link
# privately (OpenCV has no .pc in Debian's per-module packages, tinygltf none at all).
file(RELATIVE_PATH bodies_pc_prefix "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" bodies_pc_prefix "${bodies_pc_prefix}")
set(bodies_pc_libs "")
list(REVERSE bodies_modules)
foreach(module IN LISTS bodies_modules)
  string(APPEND bodies_pc_libs " -lbodies_${module}")
endforeach()
configure_file("${PROJECT_SOURCE_DIR}/cmake/bodies.pc.in" "${PROJECT_BINARY_DIR}/bodies.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/bodies.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" DESTINATION "${CMAKE_INSTALL_DOCDIR}")

# Installs this build into a fresh prefix and builds tests/consumer against it, through the CMake
# package and through bodies.pc; the consumer's output must agree with the installed program's.
# A sanitized build's libraries need the sanitizer runtimes in the consumer too (BodiesSanitizers).
if(BODIES_ENABLE_TESTS)
  set(consumer_flags "")
  if(BODIES_ENABLE_SANITIZERS OR BODIES_ENABLE_FUZZERS)
    set(consumer_flags "-fsanitize=address,undefined")
  endif()
  add_test(NAME install_consumer_test
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/consumer/run_consumer_test.sh"
                   "${PROJECT_BINARY_DIR}" "${CMAKE_COMMAND}" "${CMAKE_CXX_COMPILER}"
                   "${consumer_flags}" "${CMAKE_CXX_COMPILER_LAUNCHER}")
  set_tests_properties(install_consumer_test PROPERTIES TIMEOUT 600)
endif()
