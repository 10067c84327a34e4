# Unit tests of the predictor model files, Eigen inference, baselines and evidence sources.
maherp_test(NAME predictors_tests SOURCES model_file_test.cpp inference_test.cpp evidence_test.cpp binding_test.cpp
  DEPS maherp::runtime)
# Its own executable: it wraps malloc to count allocations during inference.
maherp_test(NAME predictors_allocation_tests SOURCES allocation_test.cpp DEPS maherp::runtime)
