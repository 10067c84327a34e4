# maherp::eval: scores of recognition against a truth (action segmentation) and classification;
# with the simulator and the charts built, also the paper's evaluation on the reaching data.
set(eval_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/segmentation.cpp)
set(eval_deps)
if(MAHERP_BUILD_TIMELINE AND MAHERP_BUILD_SIM AND EXISTS ${PROJECT_SOURCE_DIR}/sim/CMakeLists.txt)
  file(GLOB reaching_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/reaching*.cpp)
  list(APPEND eval_sources ${reaching_sources})
  set(eval_deps maherp::sim maherp::timeline nlohmann_json::nlohmann_json)
  set(MAHERP_EVAL_REACHING ON PARENT_SCOPE)
endif()
maherp_library(NAME eval SOURCES ${eval_sources} PUBLIC_DEPS maherp::runtime PRIVATE_DEPS fmt::fmt ${eval_deps})
