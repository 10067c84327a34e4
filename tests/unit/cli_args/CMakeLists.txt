# Unit tests of the CLI's argument reader (cli/args.cpp) and of the one output option.
if(TARGET maherp_cli_args)
  maherp_test(NAME cli_args_tests SOURCES args_test.cpp DEPS maherp_cli_args)
endif()
if(TARGET maherp)
  add_test(NAME cli.output_option COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/output_option.sh
           $<TARGET_FILE:maherp> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(cli.output_option PROPERTIES LABELS unit TIMEOUT 120)
endif()
