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
