# Unit tests of the interval algebra (maherp::allen) and the consistency engine (maherp::consistency).
file(GLOB allen_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
maherp_test(NAME test_allen SOURCES ${allen_test_sources} DEPS maherp::consistency)

# `maherp allen` on the fixtures in tests/allen/: verdict lines, exit codes, located errors.
if(TARGET maherp)
  set(allen_fixtures ${PROJECT_SOURCE_DIR}/tests/allen)
  add_test(NAME allen_cli_allen1983 COMMAND maherp allen ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_allen1983 PROPERTIES PASS_REGULAR_EXPRESSION "^inconsistent\n" LABELS unit)
  add_test(NAME allen_cli_pc_only COMMAND maherp allen --pc-only ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_pc_only PROPERTIES PASS_REGULAR_EXPRESSION "^consistent\n" LABELS unit)
  add_test(NAME allen_cli_two_networks COMMAND maherp allen ${allen_fixtures}/two-networks.csp)
  set_tests_properties(allen_cli_two_networks PROPERTIES
    PASS_REGULAR_EXPRESSION "^inconsistent\n.*\nconsistent\nnetwork: 2 of 2" LABELS unit)
  foreach(bad unknown-relation:2 index:3 missing-dot:3 garbage:1)
    string(REPLACE ":" ";" parts ${bad})
    list(GET parts 0 name)
    list(GET parts 1 line)
    # the diagnostic FILE:LINE: error: and exit status 1 (printed, as a pass regex ignores the status)
    add_test(NAME allen_cli_malformed_${name}
      COMMAND sh -c "\"$0\" allen \"$1\" 2>&1; echo exit=$?" $<TARGET_FILE:maherp> ${allen_fixtures}/malformed-${name}.csp)
    set_tests_properties(allen_cli_malformed_${name} PROPERTIES
      PASS_REGULAR_EXPRESSION "malformed-${name}.csp:${line}: error: [^\n]*\n(.*\n)?exit=1" FAIL_REGULAR_EXPRESSION "^consistent|^inconsistent" LABELS unit)
  endforeach()
  add_test(NAME allen_cli_unreadable
    COMMAND sh -c "\"$0\" allen /nonexistent/file.csp; test $? -eq 2" $<TARGET_FILE:maherp>)
  set_tests_properties(allen_cli_unreadable PROPERTIES LABELS unit)
  # --generate written and read back: two networks whose verdicts brute force gives
  # (Solver.GeneratedNetworksOfTheCliTests), one inconsistent and one consistent.
  add_test(NAME allen_cli_generate_roundtrip
    COMMAND sh -c "\"$0\" allen --generate --nodes 6 --degree 5 --size 3 --seed 1 | \"$0\" allen /dev/stdin" $<TARGET_FILE:maherp>)
  set_tests_properties(allen_cli_generate_roundtrip PROPERTIES PASS_REGULAR_EXPRESSION "^inconsistent\nnetwork: A\\(n=6,d=5,s=3\\) seed=1" LABELS unit)
  add_test(NAME allen_cli_generate_roundtrip_consistent
    COMMAND sh -c "\"$0\" allen --generate --nodes 6 --degree 3 --seed 4 | \"$0\" allen /dev/stdin" $<TARGET_FILE:maherp>)
  set_tests_properties(allen_cli_generate_roundtrip_consistent PROPERTIES PASS_REGULAR_EXPRESSION "^consistent\nnetwork: A\\(n=6,d=3,s=6.5\\) seed=4" LABELS unit)
endif()
if(TARGET maherp)
  # --restarts: the same verdict as without (Allen's network needs search), restarts counted;
  # a value that is not a whole number is a usage error.
  add_test(NAME allen_cli_restarts COMMAND maherp allen --lookahead 0 --restarts 1 --json ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_restarts PROPERTIES
    PASS_REGULAR_EXPRESSION "\"restarts\": [1-9][0-9]*,.*\"verdict\": \"inconsistent\"" LABELS unit)
  add_test(NAME allen_cli_restarts_bad
    COMMAND sh -c "\"$0\" allen --restarts 1.5 \"$1\"; test $? -eq 2" $<TARGET_FILE:maherp> ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_restarts_bad PROPERTIES LABELS unit)
  # --lookahead: Allen's network is decided by probes alone (each branch of its pairs fails).
  add_test(NAME allen_cli_lookahead COMMAND maherp allen --lookahead 4 --json ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_lookahead PROPERTIES
    PASS_REGULAR_EXPRESSION "\"lookahead_probes\": [1-9][0-9]*,.*\"verdict\": \"inconsistent\"" LABELS unit)
  # --time-limit: a limit already passed at the first search node gives `unknown`, exit status 0.
  add_test(NAME allen_cli_time_limit
    COMMAND sh -c "\"$0\" allen --time-limit 1e-12 \"$1\"; echo exit=$?" $<TARGET_FILE:maherp> ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_time_limit PROPERTIES PASS_REGULAR_EXPRESSION "^unknown\n.*exit=0" LABELS unit)
  add_test(NAME allen_cli_time_limit_bad
    COMMAND sh -c "\"$0\" allen --time-limit -3 \"$1\"; test $? -eq 2" $<TARGET_FILE:maherp> ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_time_limit_bad PROPERTIES LABELS unit)
  # --kernel: the portable loop gives the same verdict and says so; an unknown name exits 2.
  add_test(NAME allen_cli_kernel COMMAND maherp allen --kernel portable --json ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_kernel PROPERTIES
    PASS_REGULAR_EXPRESSION "\"closure_kernel\": \"portable\",.*\"verdict\": \"inconsistent\"" LABELS unit)
  add_test(NAME allen_cli_kernel_bad
    COMMAND sh -c "\"$0\" allen --kernel sse9 \"$1\"; test $? -eq 2" $<TARGET_FILE:maherp> ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_kernel_bad PROPERTIES LABELS unit)
  # --lookahead-after 0: probes from the root (Allen's network needs search); a fraction is a
  # usage error.
  add_test(NAME allen_cli_lookahead_after COMMAND maherp allen --lookahead-after 0 --json ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_lookahead_after PROPERTIES
    PASS_REGULAR_EXPRESSION "\"lookahead_probes\": [1-9][0-9]*,.*\"verdict\": \"inconsistent\"" LABELS unit)
  add_test(NAME allen_cli_lookahead_after_bad
    COMMAND sh -c "\"$0\" allen --lookahead-after 0.5 \"$1\"; test $? -eq 2" $<TARGET_FILE:maherp> ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_lookahead_after_bad PROPERTIES LABELS unit)
  # numbers that are not finite are usage errors too, before any conversion
  foreach(bad max-nodes:nan max-nodes:inf restarts:nan lookahead:-inf)
    string(REPLACE ":" ";" parts ${bad})
    list(GET parts 0 option)
    list(GET parts 1 value)
    add_test(NAME allen_cli_${option}_${value}
      COMMAND sh -c "\"$0\" allen --$1 $2 \"$3\" 2>&1; echo exit=$?" $<TARGET_FILE:maherp> ${option} ${value} ${allen_fixtures}/allen1983.csp)
    set_tests_properties(allen_cli_${option}_${value} PROPERTIES
      PASS_REGULAR_EXPRESSION "--${option}: must be a whole number[^\n]*\n.*exit=2" LABELS unit)
  endforeach()
  add_test(NAME allen_cli_generate_nan
    COMMAND sh -c "\"$0\" allen --generate --nodes 10 --degree nan 2>&1; echo exit=$?" $<TARGET_FILE:maherp>)
  set_tests_properties(allen_cli_generate_nan PROPERTIES
    PASS_REGULAR_EXPRESSION "--degree: must be a number[^\n]*\n.*exit=2" LABELS unit)
  add_test(NAME allen_cli_lookahead_bad
    COMMAND sh -c "\"$0\" allen --lookahead -1 \"$1\"; test $? -eq 2" $<TARGET_FILE:maherp> ${allen_fixtures}/allen1983.csp)
  set_tests_properties(allen_cli_lookahead_bad PROPERTIES LABELS unit)
endif()
