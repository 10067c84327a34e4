# Command-line behaviour: exit codes, JSON output, fmt modes, explain.
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:maherp> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES LABELS cli TIMEOUT 120)
add_test(NAME filter_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/filter_cli_test.sh $<TARGET_FILE:maherp> ${PROJECT_SOURCE_DIR})
set_tests_properties(filter_cli PROPERTIES LABELS cli TIMEOUT 120)
add_test(NAME forecast_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/forecast_cli_test.sh $<TARGET_FILE:maherp> ${PROJECT_SOURCE_DIR})
set_tests_properties(forecast_cli PROPERTIES LABELS cli TIMEOUT 120)
