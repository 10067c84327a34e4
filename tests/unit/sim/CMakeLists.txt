# Unit tests of the reaching data generator (sim/) and the data-set reader (runtime/dataset).
if(NOT TARGET maherp::sim)
  return()
endif()
maherp_test(NAME sim_tests
  SOURCES test_arm.cpp test_derivatives.cpp test_reach.cpp test_dataset.cpp test_ilqr.cpp
  DEPS maherp::sim maherp::runtime fmt::fmt)
if(TARGET maherp)
  add_test(NAME sim.cli_errors COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks.sh $<TARGET_FILE:maherp>
           ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
  set_tests_properties(sim.cli_errors PROPERTIES LABELS unit TIMEOUT 120)
endif()
