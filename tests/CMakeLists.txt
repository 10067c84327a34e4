# The test suite: unit tests per part, diagnostics/parse/lowering corpora, install smoke test.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every folder tests/unit/<part>/ with a CMakeLists.txt defines that part's test executable.
file(GLOB unit_parts LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(part ${unit_parts})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

if(TARGET maherp)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)
endif()
# The language server's tests drive `maherp lsp`.
if(TARGET maherp AND TARGET maherp::lsp)
  add_subdirectory(lsp)
endif()
# Every fuzz target's corpus, replayed once (a fuzz build makes libFuzzer targets there instead).
if(NOT MAHERP_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/corpus.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/corpus.cmake)
endif()
