# maherp::lsp: the language server for .task files (JSON-RPC over stdio), on the compiler front end.
file(GLOB lsp_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
find_package(Threads REQUIRED)
maherp_library(NAME lsp SOURCES ${lsp_sources} PUBLIC_DEPS maherp::compiler nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Threads::Threads)
target_include_directories(maherp_lsp PRIVATE ${PROJECT_BINARY_DIR}/generated)
