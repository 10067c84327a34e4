# maherp::timeline: OpenCV charts of intervals, beliefs, witness scenarios and evaluation plots.
# OpenCV stays private: the public headers speak in plain structs and PNG bytes.
file(GLOB timeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
maherp_library(NAME timeline DIR ${CMAKE_CURRENT_SOURCE_DIR} SOURCES ${timeline_sources}
  PUBLIC_DEPS maherp::tables PRIVATE_DEPS maherp::png ${MAHERP_OPENCV_DRAW_LIBS} fmt::fmt)
target_include_directories(maherp_timeline SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
