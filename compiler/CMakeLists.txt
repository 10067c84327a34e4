# maherp::compiler: name resolution, checks, Allen consistency and lowering to runtime tables.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/allen/CMakeLists.txt)
  add_subdirectory(allen)
endif()
file(GLOB compiler_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lower/*.cpp)
set(compiler_deps maherp::grammar maherp::tables)
if(TARGET maherp::consistency)
  list(APPEND compiler_deps maherp::consistency)
endif()
maherp_library(NAME compiler SOURCES ${compiler_sources} PUBLIC_DEPS ${compiler_deps} PRIVATE_DEPS fmt::fmt)
