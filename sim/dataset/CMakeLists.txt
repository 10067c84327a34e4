# maherp::dataset: the reader of the simulator's data sets (docs/datasets.md), used by training,
# evaluation, the tool and the Python module; the writer is part of maherp::sim.
maherp_library(NAME dataset DIR ${CMAKE_CURRENT_SOURCE_DIR} SOURCES src/dataset.cpp
  PUBLIC_DEPS maherp::support
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)
