bodies_library(measure
  SOURCES
    cross_section.cc
    measurements.cc
    mesh_measure.cc
    polygon.cc
  DEPS bodies::model nlohmann_json::nlohmann_json)

bodies_test(measure_test
  SOURCES
    cross_section_test.cc
    measurements_test.cc
    mesh_measure_test.cc
    polygon_test.cc
  DEPS bodies::measure)
