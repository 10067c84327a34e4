# Unit tests of the recursive filter against independent references (naive forward, brute force
# over segmentations, Monte Carlo), and a binary that counts heap allocations during step.
maherp_test(NAME filter_tests
  SOURCES test_filter_forward.cpp test_filter_brute.cpp test_filter_recognition.cpp
    test_filter_online.cpp test_filter_lag.cpp test_filter_projection.cpp
  DEPS maherp::runtime fmt::fmt)
maherp_test(NAME filter_alloc_tests SOURCES test_filter_alloc.cpp DEPS maherp::runtime fmt::fmt)
