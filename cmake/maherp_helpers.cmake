# Helpers shared by every maherp library target.

# maherp_library(NAME <part> SOURCES ... [DIR <dir>] [INTERNAL_DIR <dir>] [PUBLIC_DEPS ...]
#                [PRIVATE_DEPS ...])
# Creates target maherp_<part> with alias maherp::<part>, public headers in <dir>/include/
# (installed), headers shared with the other maherp libraries but not with consumers in
# INTERNAL_DIR (on the include path of the build tree only, never installed), installed and
# exported as maherp::<part>. Every target asks its consumers for C++20 (its public headers use
# it).
function(maherp_library)
  cmake_parse_arguments(ARG "" "NAME;DIR;INTERNAL_DIR" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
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
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${ARG_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(ARG_INTERNAL_DIR)
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${ARG_INTERNAL_DIR}>)
  endif()
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  maherp_warnings(${target})
  install(TARGETS ${target} EXPORT maherpTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(EXISTS ${ARG_DIR}/include)
    install(DIRECTORY ${ARG_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
  maherp_record_part(${ARG_NAME} ${ARG_PUBLIC_DEPS} ${ARG_PRIVATE_DEPS})
endfunction()

# maherp_umbrella(NAME <part> PARTS ...): an interface target maherp::<part> that links the given
# parts, for consumers that want all of them under one name.
function(maherp_umbrella)
  cmake_parse_arguments(ARG "" "NAME" "PARTS" ${ARGN})
  set(target maherp_${ARG_NAME})
  add_library(${target} INTERFACE)
  add_library(maherp::${ARG_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME})
  set(deps)
  foreach(part ${ARG_PARTS})
    list(APPEND deps maherp::${part})
  endforeach()
  target_link_libraries(${target} INTERFACE ${deps})
  install(TARGETS ${target} EXPORT maherpTargets)
  maherp_record_part(${ARG_NAME} ${deps})
endfunction()

# maherp_record_part(<part> <dep>...): remembers an exported part, the maherp parts it links and
# the packages its link interface needs (public or private dependencies alike: the libraries are
# static), for maherpConfig.cmake, which looks up only what the parts a consumer asks for need.
function(maherp_record_part part)
  set(parts)
  set(packages)
  foreach(dep ${ARGN})
    if(dep MATCHES "^maherp::(.+)$")
      list(APPEND parts ${CMAKE_MATCH_1})
    elseif(dep MATCHES "opencv")
      list(APPEND packages OpenCV)
    elseif(dep MATCHES "^(fmt|nlohmann_json|Eigen3|PNG|Threads)::")
      list(APPEND packages ${CMAKE_MATCH_1})
    elseif(dep MATCHES "^taocpp::pegtl$")
      list(APPEND packages pegtl)
    endif()
  endforeach()
  list(REMOVE_DUPLICATES packages)
  set_property(GLOBAL APPEND PROPERTY MAHERP_EXPORTED_PARTS ${part})
  set_property(GLOBAL APPEND_STRING PROPERTY MAHERP_PART_TABLE
    "set(_maherp_deps_${part} ${parts})\nset(_maherp_packages_${part} ${packages})\n")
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

# maherp_forbid_links(<target> <forbidden>...): fails the configuration when <target> links any of
# the forbidden targets, directly or through the libraries it links (the link graph is part of the
# architecture: docs/architecture.md).
function(maherp_forbid_links target)
  set(seen)
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(aliased ${t} ALIASED_TARGET)
    if(aliased)
      list(APPEND queue ${aliased})
      continue()
    endif()
    get_target_property(type ${t} TYPE)
    set(deps)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${t} LINK_LIBRARIES)
      if(direct)
        list(APPEND deps ${direct})
      endif()
    endif()
    get_target_property(interface ${t} INTERFACE_LINK_LIBRARIES)
    if(interface)
      list(APPEND deps ${interface})
    endif()
    foreach(dep ${deps})
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.+)>$" "\\1" dep "${dep}")
      list(APPEND queue ${dep})
    endforeach()
  endwhile()
  foreach(bad ${ARGN})
    if(bad IN_LIST seen)
      message(FATAL_ERROR "maherp: ${target} links ${bad}, which it must not (docs/architecture.md)")
    endif()
  endforeach()
endfunction()
