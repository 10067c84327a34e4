# maherp::eval: scores of recognition against a truth (action segmentation) and classification.
file(GLOB eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
maherp_library(NAME eval SOURCES ${eval_sources} PUBLIC_DEPS maherp::runtime PRIVATE_DEPS fmt::fmt)
