# Training tests (libtorch): Eigen/libtorch parity, tiny training runs on simulated reaches.
if(NOT TARGET maherp::training OR NOT TARGET maherp::sim)
  return()
endif()
maherp_test(NAME training_tests SOURCES training_test.cpp DEPS maherp::training maherp::sim maherp::runtime)
if(TARGET maherp)
  add_test(NAME training.cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks.sh $<TARGET_FILE:maherp>
           ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
  set_tests_properties(training.cli PROPERTIES LABELS unit TIMEOUT 600)
endif()
