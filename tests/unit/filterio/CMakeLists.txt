# Unit tests of the evidence file, the joint-prior sampler and synthetic evidence.
file(GLOB filterio_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
maherp_test(NAME filterio_tests SOURCES ${filterio_test_sources}
  DEPS maherp::runtime fmt::fmt nlohmann_json::nlohmann_json)
