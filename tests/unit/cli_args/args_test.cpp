// Tests of the CLI argument reader: parsing, aliases and every typed getter's rejection.
#include "args.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace maherp::cli {
namespace {

// Parses `argv` against options a..z of every kind used by the commands.
args parsed(std::vector<std::string_view> argv) {
  args a;
  a.flag("quiet", "q").output_option().alias("out", "output");
  for (const char* name : {"n", "x", "t", "l", "seed"}) a.option(name);
  a.parse(argv);
  return a;
}

// The message of the usage_error that `f` throws ("" when it throws none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const usage_error& e) {
    return e.message;
  }
  return "";
}

TEST(cli_args, output_is_one_option_under_three_names) {
  for (auto argv : std::vector<std::vector<std::string_view>>{{"-o", "f.json"},
                                                              {"--output", "f.json"},
                                                              {"--output=f.json"},
                                                              {"--out", "f.json"},
                                                              {"--out=f.json"}}) {
    auto a = parsed(argv);
    ASSERT_TRUE(a.output()) << argv[0];
    EXPECT_EQ(*a.output(), "f.json") << argv[0];
  }
  EXPECT_FALSE(parsed({"-q"}).output());
  // Without the alias, --out is unknown.
  args plain;
  plain.output_option();
  EXPECT_EQ(error_of([&] {
              std::vector<std::string_view> argv{"--out", "x"};
              plain.parse(argv);
            }),
            "unknown option '--out'");
}

TEST(cli_args, unknown_flags_and_missing_values_are_usage_errors) {
  EXPECT_EQ(error_of([] { parsed({"--frobnicate"}); }), "unknown option '--frobnicate'");
  EXPECT_EQ(error_of([] { parsed({"-z"}); }), "unknown option '-z'");
  EXPECT_EQ(error_of([] { parsed({"-o"}); }), "option '-o' needs a value");
  EXPECT_EQ(error_of([] { parsed({"--quiet=1"}); }), "option '--quiet' takes no value");
  auto a = parsed({"--", "-o", "x"});
  EXPECT_EQ(a.positional(), (std::vector<std::string>{"-o", "x"}));
}

TEST(cli_args, integer_accepts_decimal_whole_numbers_in_range) {
  EXPECT_EQ(parsed({"--n", "12"}).integer("n", 1, 12), 12);
  EXPECT_EQ(parsed({"--n=-3"}).integer("n", -3, 0), -3);
  EXPECT_FALSE(parsed({}).integer("n", 0, 1));
  for (const char* bad :
       {"13", "0", "1.0", "1e1", "0x10", "", "12abc", " 12", "+5", "99999999999999999999"}) {
    EXPECT_EQ(error_of([&] {
                parsed({"--n", bad}).integer("n", 1, 12);
              }),
              std::string("--n: must be a whole number in 1..12, not '") + bad + "'")
        << bad;
  }
}

TEST(cli_args, unsigned_integer_covers_every_seed) {
  EXPECT_EQ(parsed({"--seed", "18446744073709551615"}).unsigned_integer("seed"),
            18446744073709551615ull);
  EXPECT_EQ(parsed({"--seed", "0"}).unsigned_integer("seed"), 0u);
  for (const char* bad : {"-1", "18446744073709551616", "1.5", "x"}) {
    EXPECT_EQ(
        error_of([&] {
          parsed({"--seed", bad}).unsigned_integer("seed");
        }),
        std::string("--seed: must be a whole number in 0..18446744073709551615, not '") + bad + "'")
        << bad;
  }
}

TEST(cli_args, number_accepts_finite_decimals_in_range) {
  EXPECT_EQ(parsed({"--x", "0.5"}).number("x", 0, 1), 0.5);
  EXPECT_EQ(parsed({"--x", "1e-3"}).number("x", 0, 1), 1e-3);
  EXPECT_EQ(parsed({"--x", "-2"}).number("x", -2, 1), -2.0);
  for (const char* bad : {"nan", "inf", "-inf", "1.5", "0x1p-2", "0.5s", "", "one"}) {
    EXPECT_EQ(error_of([&] {
                parsed({"--x", bad}).number("x", 0, 1);
              }),
              std::string("--x: must be a number in 0..1, not '") + bad + "'")
        << bad;
  }
}

TEST(cli_args, seconds_take_an_optional_unit) {
  EXPECT_EQ(parsed({"--t", "12.5"}).seconds("t"), 12.5);
  EXPECT_EQ(parsed({"--t", "12.5s"}).seconds("t"), 12.5);
  EXPECT_EQ(parsed({"--t", "250ms"}).seconds("t"), 0.25);
  EXPECT_EQ(parsed({"--t", "2min"}).seconds("t"), 120.0);
  EXPECT_EQ(parsed({"--t", "0"}).seconds("t"), 0.0);
  for (const char* bad : {"3h", "-1s", "s", "", "nan", "1 s", "inf"}) {
    EXPECT_EQ(error_of([&] {
                parsed({"--t", bad}).seconds("t");
              }),
              std::string("--t: must be a time (12.5, 12.5s, 250ms, 2min), not '") + bad + "'")
        << bad;
  }
}

TEST(cli_args, lists_have_no_empty_item) {
  EXPECT_EQ(parsed({"--l", "a,b,c"}).list("l"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(parsed({"--l", "a"}).list("l"), (std::vector<std::string>{"a"}));
  for (const char* bad : {"", ",", "a,,b", "a,", ",a"}) {
    EXPECT_EQ(
        error_of([&] {
          parsed({"--l", bad}).list("l");
        }),
        std::string("--l: must be a comma-separated list with no empty item, not '") + bad + "'")
        << bad;
  }
  EXPECT_EQ(parsed({"--l", "0,10,30"}).integer_list("l", 0, 100),
            (std::vector<std::int64_t>{0, 10, 30}));
  EXPECT_EQ(error_of([] {
              parsed({"--l", "0,120"}).integer_list("l", 0, 100);
            }),
            "--l: must be comma-separated whole numbers in 0..100, not '0,120'");
  EXPECT_EQ(error_of([] {
              parsed({"--l", "0,x"}).integer_list("l", 0, 100);
            }),
            "--l: must be comma-separated whole numbers in 0..100, not '0,x'");
  EXPECT_EQ(parsed({"--l", "0.2,-0.3,0.15"}).number_list("l", 3),
            (std::vector<double>{0.2, -0.3, 0.15}));
  for (const char* bad : {"1,2", "1,2,3,4", "1,x,3", "1,,3", "1,2,nan"}) {
    EXPECT_EQ(error_of([&] {
                parsed({"--l", bad}).number_list("l", 3);
              }),
              std::string("--l: must be 3 comma-separated numbers, not '") + bad + "'")
        << bad;
  }
}

TEST(cli_args, bare_parsers_agree_with_the_getters) {
  EXPECT_EQ(parse_integer("42"), 42);
  EXPECT_FALSE(parse_integer("4 2"));
  EXPECT_EQ(parse_number("2.5e1"), 25.0);
  EXPECT_FALSE(parse_number("1e400"));  // out of double's range
  EXPECT_EQ(parse_seconds("1.5min"), 90.0);
  EXPECT_FALSE(parse_seconds("1.5hours"));
}

}  // namespace
}  // namespace maherp::cli
