// Tests of the internal JSON reader: pointers, duplicate keys, typed getters, problem collection,
// syntax-error locations; and of read_file.
#include "maherp/runtime/detail/json_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "maherp/runtime/read_file.hpp"

namespace maherp::json_reader_test {
namespace {

using namespace maherp::runtime::detail;

// Every problem of a sink as "location: reason" lines, for failure messages.
std::string all(const problem_sink& sink) {
  std::string s;
  for (const auto& p : sink.problems()) s += "  '" + p.location + "': " + p.reason + "\n";
  return s;
}

// True when the sink holds a problem at `location` whose reason contains `part`.
bool has(const problem_sink& sink, const std::string& location, const std::string& part) {
  for (const auto& p : sink.problems())
    if (p.location == location && p.reason.find(part) != std::string::npos) return true;
  return false;
}

json parse_ok(const std::string& text) {
  problem_sink sink;
  auto v = parse_json(text, sink);
  EXPECT_TRUE(v && sink.empty()) << all(sink);
  return v ? *v : json();
}

TEST(json_pointer, escapes_tilde_before_slash) {
  EXPECT_EQ(pointer_token("plain"), "plain");
  EXPECT_EQ(pointer_token("a/b"), "a~1b");
  EXPECT_EQ(pointer_token("a~b"), "a~0b");
  // "~1" in a key is a tilde then a one: it must come back as "~01", not as "~1" (a slash).
  EXPECT_EQ(pointer_token("~1"), "~01");
  EXPECT_EQ(pointer_token("/~"), "~1~0");
  EXPECT_EQ(pointer_token(""), "");
  EXPECT_EQ(pointer_child("", "a/b"), "/a~1b");
  EXPECT_EQ(pointer_child("/tracks", 3), "/tracks/3");
  EXPECT_EQ(pointer_child("/x", ""), "/x/");
}

TEST(json_pointer, every_location_resolves_with_nlohmann) {
  // An independent check: nlohmann's own RFC 6901 implementation finds what our pointer names.
  json doc = parse_ok(R"({"a/b": {"c~d": [10, {"~1": 7}]}})");
  std::string at =
      pointer_child(pointer_child(pointer_child(pointer_child("", "a/b"), "c~d"), 1), "~1");
  EXPECT_EQ(at, "/a~1b/c~0d/1/~01");
  EXPECT_EQ(doc.at(json::json_pointer(at)), 7);
}

TEST(json_parse, rejects_duplicate_keys_at_their_location) {
  problem_sink sink;
  auto v =
      parse_json(R"({"a": 1, "b": {"c": [ {"d": 1, "d": 2} ], "c/~": 0, "c/~": 1}, "a": 3})", sink);
  ASSERT_TRUE(v);
  EXPECT_EQ(sink.size(), 3u) << all(sink);
  EXPECT_TRUE(has(sink, "/b/c/0/d", "duplicate key 'd'")) << all(sink);
  EXPECT_TRUE(has(sink, "/b/c~1~0", "duplicate key 'c/~'")) << all(sink);
  EXPECT_TRUE(has(sink, "/a", "duplicate key 'a'")) << all(sink);
  // Duplicates are soft: the values are still readable.
  EXPECT_TRUE(sink.values_sound());
}

TEST(json_parse, same_key_in_sibling_objects_is_not_a_duplicate) {
  parse_ok(R"([{"a": 1}, {"a": 2}, {"b": {"a": 3}, "a": 4}])");
}

TEST(json_parse, duplicate_in_a_later_array_element_is_located_at_that_element) {
  problem_sink sink;
  parse_json(R"({"x": [[1, 2], {"k": 0}, {"k": 1, "k": 2}]})", sink);
  EXPECT_TRUE(has(sink, "/x/2/k", "duplicate")) << all(sink);
}

TEST(json_parse, syntax_errors_give_line_and_column) {
  problem_sink sink;
  auto v = parse_json("{\n  \"a\": 1,\n  \"b\" 2\n}", sink);
  EXPECT_FALSE(v);
  ASSERT_EQ(sink.size(), 1u);
  EXPECT_EQ(sink.problems()[0].location, "");
  // The '2' that should have been a ':' is on line 3, column 7.
  EXPECT_NE(sink.problems()[0].reason.find("not valid JSON at line 3, column 7"), std::string::npos)
      << sink.problems()[0].reason;
  problem_sink empty;
  EXPECT_FALSE(parse_json("", empty));
  EXPECT_NE(empty.problems().at(0).reason.find("line 1, column 1"), std::string::npos);
  problem_sink nan;
  EXPECT_FALSE(parse_json(R"({"dt": NaN})", nan));
  EXPECT_EQ(nan.size(), 1u);
}

TEST(json_parse, syntax_error_is_the_only_problem_even_after_a_duplicate) {
  problem_sink sink;
  EXPECT_FALSE(parse_json(R"({"a": 1, "a": 2, )", sink));
  ASSERT_EQ(sink.size(), 1u) << all(sink);
  EXPECT_NE(sink.problems()[0].reason.find("not valid JSON"), std::string::npos);
}

TEST(json_parse, line_column_counts_from_one) {
  EXPECT_EQ(line_column("ab\ncd", 0), "line 1, column 1");
  EXPECT_EQ(line_column("ab\ncd", 2), "line 1, column 3");
  EXPECT_EQ(line_column("ab\ncd", 3), "line 2, column 1");
  EXPECT_EQ(line_column("ab", 99), "line 1, column 3");
}

TEST(json_getters, each_type_rejects_the_others) {
  const json values = parse_ok(R"([null, true, 3, 2.5, "s", [1], {"a": 1}])");
  // Which element each getter accepts.
  for (std::size_t i = 0; i < values.size(); ++i) {
    const json& v = values[i];
    problem_sink s;
    EXPECT_EQ(read_string(v, "/v", s).has_value(), i == 4);
    EXPECT_EQ(read_boolean(v, "/v", s).has_value(), i == 1);
    EXPECT_EQ(read_integer(v, "/v", s, -10, 10).has_value(), i == 2);
    EXPECT_EQ(read_number(v, "/v", s).has_value(), i == 2 || i == 3);
    EXPECT_EQ(read_array(v, "/v", s) != nullptr, i == 5);
    EXPECT_EQ(read_object(v, "/v", s) != nullptr, i == 6);
    // Every rejection is one problem at the value's location.
    const std::size_t rejections = 6 - (i == 2 ? 2 : 1) + (i == 0 ? 1 : 0);
    EXPECT_EQ(s.size(), rejections) << i << "\n" << all(s);
    for (const auto& p : s.problems()) EXPECT_EQ(p.location, "/v");
  }
}

TEST(json_getters, messages_name_the_expected_and_the_found_type) {
  problem_sink s;
  read_string(json(1), "/a", s);
  read_number(json("1"), "/b", s);
  read_integer(json(2.0), "/c", s, 0, 9);
  read_boolean(json(nullptr), "/d", s);
  read_array(json::object(), "/e", s, "an array of tracks");
  EXPECT_TRUE(has(s, "/a", "must be a string, not an integer")) << all(s);
  EXPECT_TRUE(has(s, "/b", "must be a number, not a string")) << all(s);
  EXPECT_TRUE(has(s, "/c", "must be an integer, not a number")) << all(s);
  EXPECT_TRUE(has(s, "/d", "must be true or false, not null")) << all(s);
  EXPECT_TRUE(has(s, "/e", "must be an array of tracks, not an object")) << all(s);
}

TEST(json_getters, integers_are_checked_against_their_range) {
  problem_sink s;
  EXPECT_EQ(read_integer(json(5), "", s, 5, 5), 5);
  EXPECT_EQ(read_integer(json(-3), "", s, -3, 0), -3);
  EXPECT_TRUE(s.empty()) << all(s);
  EXPECT_FALSE(read_integer(json(6), "/hi", s, 0, 5));
  EXPECT_FALSE(read_integer(json(-1), "/lo", s, 0, 5));
  // Larger than any int64: nlohmann holds it unsigned.
  EXPECT_FALSE(read_integer(parse_ok("18446744073709551615"), "/huge", s, 0, 5));
  EXPECT_FALSE(read_integer(parse_ok("-9223372036854775808"), "/tiny", s, 0, 5));
  EXPECT_TRUE(has(s, "/hi", "6 is above 5")) << all(s);
  EXPECT_TRUE(has(s, "/lo", "-1 is below 0")) << all(s);
  EXPECT_TRUE(has(s, "/huge", "18446744073709551615 is above 5")) << all(s);
  EXPECT_TRUE(has(s, "/tiny", "below 0")) << all(s);
  // An unsigned value in range but below lo.
  problem_sink t;
  EXPECT_FALSE(read_integer(json(std::uint64_t{3}), "/u", t, 4, 9));
  EXPECT_TRUE(has(t, "/u", "3 is below 4")) << all(t);
}

TEST(json_getters, numbers_must_be_finite) {
  // Text cannot hold an infinity (nlohmann refuses 1e999), but a value built in memory can.
  problem_sink text;
  EXPECT_FALSE(parse_json("[1e999]", text));
  ASSERT_EQ(text.size(), 1u);
  EXPECT_NE(text.problems()[0].reason.find("not valid JSON"), std::string::npos);
  EXPECT_EQ(text.problems()[0].reason.find("json.exception"), std::string::npos)
      << text.problems()[0].reason;
  problem_sink s;
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(read_number(json(inf), "/0", s));
  EXPECT_FALSE(read_number(json(-inf), "/1", s));
  EXPECT_EQ(read_number(parse_ok("1e308"), "/2", s), 1e308);
  EXPECT_EQ(s.size(), 2u) << all(s);
  EXPECT_TRUE(has(s, "/0", "must be a finite number")) << all(s);
}

TEST(json_getters, arrays_of_a_type_report_each_bad_element) {
  problem_sink s;
  EXPECT_EQ(read_strings(parse_ok(R"(["a", "b"])"), "/l", s), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(read_numbers(parse_ok("[1, 2.5]"), "/n", s), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(read_integers(parse_ok("[0, 3]"), "/i", s, 0, 3), (std::vector<std::int64_t>{0, 3}));
  EXPECT_TRUE(s.empty()) << all(s);
  EXPECT_FALSE(read_strings(parse_ok(R"(["a", 1, "c", null])"), "/l", s));
  EXPECT_FALSE(read_numbers(parse_ok(R"([1, "2"])"), "/n", s));
  EXPECT_FALSE(read_integers(parse_ok("[0, 4, 1.5]"), "/i", s, 0, 3));
  EXPECT_FALSE(read_strings(json("a"), "/s", s));
  EXPECT_EQ(s.size(), 6u) << all(s);
  EXPECT_TRUE(has(s, "/l/1", "must be a string")) << all(s);
  EXPECT_TRUE(has(s, "/l/3", "must be a string, not null")) << all(s);
  EXPECT_TRUE(has(s, "/n/1", "must be a number")) << all(s);
  EXPECT_TRUE(has(s, "/i/1", "4 is above 3")) << all(s);
  EXPECT_TRUE(has(s, "/i/2", "must be an integer")) << all(s);
  EXPECT_TRUE(has(s, "/s", "must be an array of strings, not a string")) << all(s);
}

TEST(json_object, unknown_keys_are_reported_and_x_extensions_ignored) {
  problem_sink s;
  json doc = parse_ok(R"({"a": 1, "b/c": 2, "x-note": "ok", "confidnce": 1})");
  json_object o(doc, "/top", s, {"a", "confidence"});
  EXPECT_TRUE(o.ok());
  EXPECT_EQ(s.size(), 2u) << all(s);
  EXPECT_TRUE(has(s, "/top/b~1c", "unknown field 'b/c' (known here: a, confidence)")) << all(s);
  EXPECT_TRUE(has(s, "/top/confidnce", "unknown field 'confidnce'")) << all(s);
  EXPECT_TRUE(s.values_sound());
  problem_sink strict;
  json_object r(doc, "", strict, {"a", "b/c", "confidnce"}, extensions::rejected);
  EXPECT_TRUE(has(strict, "/x-note", "unknown field")) << all(strict);
}

TEST(json_object, not_an_object_is_one_problem_and_getters_stay_silent) {
  problem_sink s;
  const json list = json::array();
  json_object o(list, "/t", s, {"a"}, extensions::ignored, "a track object");
  EXPECT_FALSE(o.ok());
  EXPECT_FALSE(o.string("a"));
  EXPECT_FALSE(o.number_or("b", 1.0));
  EXPECT_FALSE(o.object("c", {}).ok());
  ASSERT_EQ(s.size(), 1u) << all(s);
  EXPECT_TRUE(has(s, "/t", "must be a track object, not an array"));
}

TEST(json_object, required_and_optional_fields) {
  problem_sink s;
  json doc = parse_ok(R"({"name": "n", "n": 3, "x": 0.5, "flag": true, "list": ["a"],
                          "nums": [1, 2], "ints": [4], "stream": null, "window": 8,
                          "inner": {"k": 1, "zz": 2}})");
  json_object o(doc, "", s,
                {"name", "n", "x", "flag", "list", "nums", "ints", "stream", "window", "inner"});
  EXPECT_EQ(o.string("name"), "n");
  EXPECT_EQ(o.integer("n", 0, 3), 3);
  EXPECT_EQ(o.number("x"), 0.5);
  EXPECT_EQ(o.boolean("flag"), true);
  EXPECT_EQ(o.strings("list"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(o.numbers("nums"), (std::vector<double>{1, 2}));
  EXPECT_EQ(o.integers("ints", 0, 9), (std::vector<std::int64_t>{4}));
  auto stream = o.string_or_null("stream");
  ASSERT_TRUE(stream);
  EXPECT_FALSE(*stream);
  auto window = o.integer_or_null("window", 1, 100);
  ASSERT_TRUE(window && *window);
  EXPECT_EQ(**window, 8);
  EXPECT_EQ(o.number_or("absent", 1.0), 1.0);
  EXPECT_EQ(o.string_or("absent", "d"), "d");
  EXPECT_EQ(o.boolean_or("absent", false), false);
  EXPECT_EQ(o.integer_or("absent", 0, 1, 1), 1);
  EXPECT_TRUE(s.empty()) << all(s);

  auto inner = o.object("inner", {"k"});
  EXPECT_TRUE(inner.ok());
  EXPECT_EQ(inner.integer("k", 0, 1), 1);
  EXPECT_TRUE(has(s, "/inner/zz", "unknown field 'zz'")) << all(s);

  // Missing required fields are reported at the object, each once; present-but-bad optionals at
  // their own pointer.
  problem_sink m;
  const json bad = parse_ok(R"({"x": "no", "stream": 5, "window": 0})");
  json_object e(bad, "/o", m, {"x", "stream", "window"});
  EXPECT_FALSE(e.string("name"));
  EXPECT_FALSE(e.integer("n", 0, 1));
  EXPECT_FALSE(e.number_or("x", 1.0));
  EXPECT_FALSE(e.string_or_null("stream"));
  EXPECT_FALSE(e.integer_or_null("window", 1, 9));
  EXPECT_FALSE(e.string_or_null("other", true));
  EXPECT_FALSE(e.object("inner", {}).ok());
  EXPECT_EQ(m.size(), 7u) << all(m);
  EXPECT_TRUE(has(m, "/o", "missing required field 'name'")) << all(m);
  EXPECT_TRUE(has(m, "/o", "missing required field 'n'")) << all(m);
  EXPECT_TRUE(has(m, "/o", "missing required field 'other'")) << all(m);
  EXPECT_TRUE(has(m, "/o", "missing required field 'inner'")) << all(m);
  EXPECT_TRUE(has(m, "/o/x", "must be a number, not a string")) << all(m);
  EXPECT_TRUE(has(m, "/o/stream", "must be a string or null, not an integer")) << all(m);
  EXPECT_TRUE(has(m, "/o/window", "0 is below 1")) << all(m);
  EXPECT_FALSE(m.values_sound());
}

TEST(problem_sink, collects_several_problems_then_stops_with_a_note) {
  problem_sink s(3);
  json doc = parse_ok(R"({"a": 1, "b": 2})");
  json_object o(doc, "", s, {"a", "b", "c", "d"});
  o.string("a");
  o.string("b");
  EXPECT_EQ(s.size(), 2u);
  EXPECT_FALSE(s.full());
  o.string("c");
  o.string("d");
  o.string("e");
  EXPECT_TRUE(s.full());
  ASSERT_EQ(s.size(), 4u) << all(s);
  EXPECT_EQ(s.problems()[0].location, "/a");
  EXPECT_EQ(s.problems()[1].location, "/b");
  EXPECT_EQ(s.problems()[2].reason, "missing required field 'c'");
  EXPECT_EQ(s.problems()[3].location, "");
  EXPECT_EQ(s.problems()[3].reason, "too many problems; stopped after 3");
  EXPECT_FALSE(s.values_sound());
}

TEST(problem_sink, soft_problems_keep_values_sound) {
  problem_sink s;
  s.add_soft("/a", "unknown field 'a'");
  EXPECT_TRUE(s.values_sound());
  EXPECT_FALSE(s.empty());
  s.add("/b", "must be a string");
  EXPECT_FALSE(s.values_sound());
}

TEST(read_file, reads_bytes_and_names_the_file_when_it_cannot) {
  const auto dir = std::filesystem::temp_directory_path() / "maherp_read_file_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "a.txt";
  {
    std::ofstream out(file, std::ios::binary);
    out << "one\r\ntwo\0three";
  }
  auto ok = runtime::read_file(file);
  ASSERT_TRUE(ok) << ok.error();
  EXPECT_EQ(*ok.value, std::string("one\r\ntwo"));  // the literal stops at its NUL
  EXPECT_TRUE(ok.error().empty());

  auto missing = runtime::read_file(dir / "none.txt");
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.error().find("cannot read '" + (dir / "none.txt").string() + "'"),
            std::string::npos)
      << missing.error();
  auto directory = runtime::read_file(dir);
  EXPECT_FALSE(directory);
  EXPECT_NE(directory.error().find("is a directory"), std::string::npos) << directory.error();
  auto large = runtime::read_file(file, 4);
  EXPECT_FALSE(large);
  EXPECT_NE(large.error().find("too large"), std::string::npos) << large.error();
  std::ofstream(dir / "empty.txt").close();
  auto empty = runtime::read_file(dir / "empty.txt");
  ASSERT_TRUE(empty) << empty.error();
  EXPECT_TRUE(empty.value->empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace maherp::json_reader_test
