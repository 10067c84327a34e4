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
option(MAHERP_BUILD_TRAINING "Build the predictor training tool (needs libtorch-dev)" OFF)
option(MAHERP_BUILD_PYTHON "Build the Python module when Python's headers and pybind11 are found" ON)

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
  # Linked as shared libraries, OpenCV's core and its dependencies (LAPACK and OpenBLAS, TBB, GLX
  # and X11) cost about 6 ms of dynamic loading and relocation at every start of the tool, most
  # of a run that prints --help or decides a small network. Debian's libopencv-*-dev ship the static
  # archives too: linked from those, only the drawing code that is used comes in, and no LAPACK.
  # Only executables with the property MAHERP_STATIC_OPENCV (the maherp tool) link the archives;
  # the others (the tests, which also load OpenCV's shared image codecs) keep the shared libraries,
  # so that no program holds two copies of OpenCV.
  option(MAHERP_STATIC_OPENCV "Link OpenCV's drawing modules statically into the maherp tool" ON)
  if(MAHERP_STATIC_OPENCV)
    find_library(MAHERP_OPENCV_IMGPROC_ARCHIVE NAMES libopencv_imgproc.a)
    find_library(MAHERP_OPENCV_CORE_ARCHIVE NAMES libopencv_core.a)
    find_library(MAHERP_TBB_LIBRARY NAMES tbb)
    find_package(ZLIB)
    if(MAHERP_OPENCV_IMGPROC_ARCHIVE AND MAHERP_OPENCV_CORE_ARCHIVE AND MAHERP_TBB_LIBRARY
       AND ZLIB_FOUND)
      set(static_opencv "$<BOOL:$<TARGET_PROPERTY:MAHERP_STATIC_OPENCV>>")
      set(MAHERP_OPENCV_DRAW_LIBS)
      foreach(lib opencv_core opencv_imgproc)
        list(APPEND MAHERP_OPENCV_DRAW_LIBS "$<$<NOT:${static_opencv}>:${lib}>")
      endforeach()
      # what the archives' objects used here refer to: zlib (persistence), TBB (parallel_for);
      # and GLX (the OpenGL interop of cv::_InputArray), which the tool gets from
      # cli/static_opencv/no_glx.cpp instead
      foreach(lib ${MAHERP_OPENCV_IMGPROC_ARCHIVE} ${MAHERP_OPENCV_CORE_ARCHIVE} ${ZLIB_LIBRARIES}
              ${MAHERP_TBB_LIBRARY} ${CMAKE_DL_LIBS})
        list(APPEND MAHERP_OPENCV_DRAW_LIBS "$<${static_opencv}:${lib}>")
      endforeach()
      set(MAHERP_STATIC_OPENCV_FOUND ON)
    else()
      message(STATUS "maherp: OpenCV's static archives not found; linking it as shared libraries")
    endif()
  endif()
endif()

# The version, from project() above, for the code that prints or records it.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/maherp/version.hpp @ONLY)

add_subdirectory(allen)
add_subdirectory(grammar)
add_subdirectory(compiler)
add_subdirectory(runtime)
# The data-set reader sits beside the simulator's writer; the runtime's umbrella includes it, so it
# is built with or without the simulator.
add_subdirectory(sim/dataset)
maherp_umbrella(NAME runtime PARTS support tables filter predictors png dataset)
# The language server (maherp lsp) on the compiler front end.
add_subdirectory(lsp)
if(MAHERP_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
# After the simulator: the reaching evaluation is built only with it.
add_subdirectory(eval)
# cli/ defines the argument reader that maherp-train shares too, and the maherp tool when asked.
if(MAHERP_BUILD_CLI OR MAHERP_BUILD_TRAINING)
  add_subdirectory(cli)
endif()
if(MAHERP_BUILD_CLI)
  if(MAHERP_STATIC_OPENCV_FOUND)
    set_property(TARGET maherp PROPERTY MAHERP_STATIC_OPENCV ON)
    target_sources(maherp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli/static_opencv/no_glx.cpp)
  endif()
endif()
if(MAHERP_BUILD_TRAINING)
  add_subdirectory(training)
endif()

if(MAHERP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python module needs the timeline charts (maherp::timeline); after enable_testing so that its tests register.
if(MAHERP_BUILD_PYTHON AND TARGET maherp::timeline)
  add_subdirectory(python)
endif()
if(MAHERP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MAHERP_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The compiler and the language server need the tables alone: no filter, predictors or libpng.
foreach(front_end maherp::compiler maherp::lsp)
  if(TARGET ${front_end})
    maherp_forbid_links(${front_end} maherp::filter maherp_filter maherp::predictors
                        maherp_predictors maherp::png maherp_png PNG::PNG maherp::runtime)
  endif()
endforeach()

# Package export: downstream projects do find_package(maherp [COMPONENTS ...]) and link the parts
# they use (maherp::tables, maherp::filter, ... or the umbrella maherp::runtime).
get_property(MAHERP_EXPORTED_PARTS GLOBAL PROPERTY MAHERP_EXPORTED_PARTS)
get_property(MAHERP_PART_TABLE GLOBAL PROPERTY MAHERP_PART_TABLE)
install(EXPORT maherpTargets NAMESPACE maherp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/maherp)
configure_package_config_file(cmake/maherpConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/maherpConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/maherp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/maherpConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/maherpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/maherpConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/maherp)
