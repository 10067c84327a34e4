# maherp::consistency: the Allen consistency engine (closure, complete search, metric layer and
# explanations) over the algebra of maherp::allen.
file(GLOB consistency_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
maherp_library(NAME consistency DIR ${CMAKE_CURRENT_SOURCE_DIR} SOURCES ${consistency_sources}
  PUBLIC_DEPS maherp::allen)
