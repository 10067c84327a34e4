# Unit tests of the scores: hand-computed values on small fixed inputs; with the reaching
# evaluation built, its metrics and a tiny full run.
set(eval_test_sources ${CMAKE_CURRENT_SOURCE_DIR}/segmentation_test.cpp)
set(eval_test_deps maherp::metrics)
if(MAHERP_EVAL_REACHING)
  list(APPEND eval_test_sources ${CMAKE_CURRENT_SOURCE_DIR}/reaching_eval_test.cpp)
  list(APPEND eval_test_deps maherp::eval maherp::runtime maherp::sim nlohmann_json::nlohmann_json)
endif()
maherp_test(NAME eval_tests SOURCES ${eval_test_sources} DEPS ${eval_test_deps})
