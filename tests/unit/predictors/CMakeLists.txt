# Unit tests of the predictor model files, Eigen inference, baselines and evidence sources.
maherp_test(NAME predictors_tests SOURCES model_file_test.cpp options_test.cpp inference_test.cpp evidence_test.cpp binding_test.cpp scoring_test.cpp
  DEPS maherp::runtime)
# Its own executable: it wraps malloc to count allocations during inference.
maherp_test(NAME predictors_allocation_tests SOURCES allocation_test.cpp DEPS maherp::runtime)
# The shipped reaching models against the shipped test sample (skips until the models are there).
maherp_test(NAME shipped_models_tests SOURCES shipped_models_test.cpp DEPS maherp::runtime fmt::fmt)
