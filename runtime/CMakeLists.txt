# maherp::runtime: tables, loaders and the recursive filter; maherp::timeline: OpenCV charts.
# JSON and Eigen stay private: no public header of the runtime includes them.
file(GLOB runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
maherp_library(NAME runtime SOURCES ${runtime_sources}
  PUBLIC_DEPS maherp::allen
  PRIVATE_DEPS nlohmann_json::nlohmann_json Eigen3::Eigen fmt::fmt PNG::PNG)
if(MAHERP_BUILD_TIMELINE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/timeline/CMakeLists.txt)
  add_subdirectory(timeline)
endif()
