# maherp: task-language compiler, runtime tables and tools for MA-HERP.
cmake_minimum_required(VERSION 3.25)
project(maherp VERSION 0.1.0 LANGUAGES CXX DESCRIPTION "Movement-Action Hierarchical Estimation and Recursive Prediction")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(MAHERP_BUILD_TESTS "Build the test suite" ON)
option(MAHERP_BUILD_BENCH "Build the benchmarks" OFF)
option(MAHERP_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(MAHERP_BUILD_CLI "Build the maherp command line tool" ON)
option(MAHERP_BUILD_SIM "Build the reaching data generator" ON)
option(MAHERP_BUILD_TIMELINE "Build the OpenCV timeline renderer" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/maherp_helpers.cmake)

find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pegtl 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PNG REQUIRED)
# OpenCV draws the timeline charts and the simulator's previews; nothing else needs it, so a build
# without both looks for no OpenCV at all.
set(MAHERP_USES_OPENCV OFF)
if(MAHERP_BUILD_TIMELINE OR (MAHERP_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt))
  set(MAHERP_USES_OPENCV ON)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  # The libraries draw with OpenCV but encode PNG with libpng: linking OpenCV's image codecs (and
  # through them GDAL, GDCM and more) would add tens of milliseconds to every start of the tool.
  # Only the tests, which decode the charts they check, link the codecs.
  set(MAHERP_OPENCV_DRAW_LIBS opencv_core opencv_imgproc)
endif()

# The version, from project() above, for the code that prints or records it.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/maherp/version.hpp @ONLY)

add_subdirectory(allen)
add_subdirectory(grammar)
add_subdirectory(compiler)
add_subdirectory(runtime)
if(MAHERP_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
if(MAHERP_BUILD_CLI)
  add_subdirectory(cli)
endif()

if(MAHERP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MAHERP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MAHERP_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Package export: downstream projects do find_package(maherp) and link maherp::runtime.
get_property(MAHERP_EXPORTED_PARTS GLOBAL PROPERTY MAHERP_EXPORTED_PARTS)
install(EXPORT maherpTargets NAMESPACE maherp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/maherp)
configure_package_config_file(cmake/maherpConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/maherpConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/maherp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/maherpConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/maherpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/maherpConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/maherp)
