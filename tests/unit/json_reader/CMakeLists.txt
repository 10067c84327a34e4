# Unit tests of the internal JSON reader and the whole-file reader of maherp::runtime.
maherp_test(NAME json_reader_tests SOURCES json_reader_test.cpp
  DEPS maherp::runtime nlohmann_json::nlohmann_json fmt::fmt)
