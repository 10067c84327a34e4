# Training tests (libtorch): Eigen/libtorch parity, tiny training runs on simulated reaches.
if(NOT TARGET maherp::training OR NOT TARGET maherp::sim)
  return()
endif()
maherp_test(NAME training_tests SOURCES training_test.cpp DEPS maherp::training maherp::sim maherp::runtime)
