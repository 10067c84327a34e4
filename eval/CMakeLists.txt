# maherp::metrics: scores of recognition against a truth (action segmentation) and classification.
# maherp::eval: the paper's evaluation on the reaching data, built (and its header installed) only
# with the simulator and the charts.
maherp_library(NAME metrics DIR ${CMAKE_CURRENT_SOURCE_DIR}/metrics SOURCES metrics/src/segmentation.cpp
  PUBLIC_DEPS maherp::tables)
if(MAHERP_BUILD_TIMELINE AND TARGET maherp::sim)
  file(GLOB reaching_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reaching/src/*.cpp)
  maherp_library(NAME eval DIR ${CMAKE_CURRENT_SOURCE_DIR}/reaching SOURCES ${reaching_sources}
    PUBLIC_DEPS maherp::metrics maherp::tables
    PRIVATE_DEPS maherp::runtime maherp::sim maherp::timeline nlohmann_json::nlohmann_json fmt::fmt)
  set(MAHERP_EVAL_REACHING ON PARENT_SCOPE)
endif()
