# Unit tests of the language server's parts: positions (UTF-16), the lexer, the framing.
if(TARGET maherp::lsp)
  file(GLOB lsp_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  maherp_test(NAME lsp_tests SOURCES ${lsp_test_sources} DEPS maherp::lsp)
endif()
