# Unit tests of the scores: hand-computed values on small fixed inputs.
file(GLOB eval_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
maherp_test(NAME eval_tests SOURCES ${eval_test_sources} DEPS maherp::eval)
