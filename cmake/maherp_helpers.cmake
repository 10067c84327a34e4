# Helpers shared by every maherp library target.

# maherp_library(NAME <part> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates target maherp_<part> with alias maherp::<part>, public headers in include/,
# installed and exported as maherp::<part>.
function(maherp_library)
  cmake_parse_arguments(ARG "" "NAME;DIR" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_DIR)
    set(ARG_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  if(NOT ARG_SOURCES)
    message(STATUS "maherp: part '${ARG_NAME}' has no sources yet; skipped")
    return()
  endif()
  set(target maherp_${ARG_NAME})
  add_library(${target} ${ARG_SOURCES})
  add_library(maherp::${ARG_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${ARG_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  maherp_warnings(${target})
  install(TARGETS ${target} EXPORT maherpTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${ARG_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set_property(GLOBAL APPEND PROPERTY MAHERP_EXPORTED_PARTS ${ARG_NAME})
endfunction()

function(maherp_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endfunction()

# maherp_test(NAME <name> SOURCES ... DEPS ...): one GoogleTest executable, tests discovered by CTest.
function(maherp_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${ARG_NAME} PRIVATE MAHERP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()
