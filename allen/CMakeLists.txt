# maherp::allen: Allen's interval algebra (relations as 13-bit sets, converse, composition, the
# relation of two intervals, names). No dependency of its own; used by the compiler and the runtime.
maherp_library(NAME allen SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/relation.cpp)
