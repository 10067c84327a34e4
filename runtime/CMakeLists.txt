# The runtime, one library per concern, each depending only on those before it:
#   support     files, atomic writes, hashing, descriptive statistics, the JSON reader (internal)
#   tables      runtime tables (JSON, binary, validation), intervals, the evidence file format:
#               all that the compiler and the language server link
#   filter      the sampler, the recursive filter (chains, forward kernels, Viterbi, smoothing,
#               prediction, fixed lag, composites), recognition output, synthetic evidence
#   predictors  model files, Eigen inference, scoring, evidence adapters for the filter
#   png         PNG encoding (libpng)
#   timeline    OpenCV charts (a sibling: optional, MAHERP_BUILD_TIMELINE)
# maherp::runtime is the umbrella over support, tables, filter, predictors, png and dataset (the
# data-set reader, in sim/dataset/ beside the simulator's writer). JSON, Eigen and libpng stay
# private: no public header of the runtime includes them.
maherp_library(NAME support DIR ${CMAKE_CURRENT_SOURCE_DIR}/support
  INTERNAL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/support/internal
  SOURCES support/src/atomic_file.cpp support/src/read_file.cpp support/src/json_reader.cpp
    support/src/result.cpp support/src/statistics.cpp
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)

file(GLOB tables_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tables/src/*.cpp)
maherp_library(NAME tables DIR ${CMAKE_CURRENT_SOURCE_DIR}/tables SOURCES ${tables_sources}
  PUBLIC_DEPS maherp::support maherp::allen
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)

file(GLOB filter_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/filter/src/*.cpp)
maherp_library(NAME filter DIR ${CMAKE_CURRENT_SOURCE_DIR}/filter SOURCES ${filter_sources}
  PUBLIC_DEPS maherp::tables
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)

file(GLOB predictors_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/predictors/src/*.cpp)
maherp_library(NAME predictors DIR ${CMAKE_CURRENT_SOURCE_DIR}/predictors
  SOURCES ${predictors_sources}
  PUBLIC_DEPS maherp::tables
  PRIVATE_DEPS nlohmann_json::nlohmann_json Eigen3::Eigen fmt::fmt)

maherp_library(NAME png DIR ${CMAKE_CURRENT_SOURCE_DIR}/png SOURCES png/src/png.cpp
  PUBLIC_DEPS maherp::support PRIVATE_DEPS PNG::PNG)

if(MAHERP_BUILD_TIMELINE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/timeline/CMakeLists.txt)
  add_subdirectory(timeline)
endif()
