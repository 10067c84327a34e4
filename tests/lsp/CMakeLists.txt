# Tests of the language server: the scripted protocol session (Python, standard library only).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "maherp: no python3; the language server's protocol test is not registered")
  return()
endif()
add_test(NAME lsp/protocol
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/protocol_test.py $<TARGET_FILE:maherp>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(lsp/protocol PROPERTIES LABELS "lsp" TIMEOUT 300)
# Neovim's built-in LSP client as a real client; skipped (77) without nvim.
add_test(NAME lsp/neovim
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/neovim_test.py $<TARGET_FILE:maherp>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(lsp/neovim PROPERTIES LABELS "lsp;editors" TIMEOUT 300 SKIP_RETURN_CODE 77)

# The VS Code extension's grammar test: it installs the locked npm packages into the build tree
# (once) and reports SKIPPED (exit 77) when node, npm or the registry is not there. Packaging the
# .vsix (about a minute) is a command, not a test: editors/vscode/scripts/npm-test.sh DIR SRC package.
add_test(NAME editors/vscode/grammar
         COMMAND sh ${PROJECT_SOURCE_DIR}/editors/vscode/scripts/npm-test.sh ${CMAKE_BINARY_DIR}/vscode-npm
                 ${PROJECT_SOURCE_DIR} grammar)
set_tests_properties(editors/vscode/grammar PROPERTIES LABELS "lsp;editors" TIMEOUT 900 SKIP_RETURN_CODE 77)
