# Unit tests of maherp::support's descriptive statistics.
maherp_test(NAME support_tests SOURCES statistics_test.cpp DEPS maherp::support)
