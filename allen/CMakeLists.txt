# maherp::allen: Allen's interval algebra (relations as 13-bit sets, converse, composition, the
# relation of two intervals, names). No dependency of its own; used by the compiler and the runtime.
maherp_library(NAME allen SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/relation.cpp)
# The composition tables are evaluated at compile time (constinit); clang's default budget of
# 1,048,576 constexpr steps is too small for them (GCC has no such limit). It costs clang about 1 s.
target_compile_options(maherp_allen PRIVATE $<$<CXX_COMPILER_ID:Clang>:-fconstexpr-steps=2000000000>)
