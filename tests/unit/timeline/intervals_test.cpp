// Tests of the intervals file reader, validator and writer: one rejection test per rule.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "maherp/runtime/intervals.hpp"

namespace maherp::runtime {
namespace {

// A valid file; tests replace one piece of it.
std::string valid_text() {
  return R"({
  "format": "maherp.intervals", "version": 1, "task": "handover", "dt": 0.02,
  "tracks": [
    { "name": "truth",
      "intervals": [ { "label": "reach", "level": 0, "stream": "right_hand", "start": 0, "end": 41, "confidence": 1.0 },
                     { "label": "grasp", "level": 0, "stream": "right_hand", "start": 41, "end": 60 },
                     { "label": "give", "level": 1, "stream": null, "start": 0, "end": 60 } ] },
    { "name": "inferred",
      "intervals": [ { "label": "reach", "level": 0, "stream": "right_hand", "start": 0, "end": 40, "confidence": 0.5 },
                     { "label": "give", "level": 1, "start": 0, "end": 60 } ] } ],
  "beliefs": { "track": "inferred", "labels": ["reach", "grasp"], "start": 0,
               "values": [[0.9, 0.1], [0.8, 0.2], [0.333, 0.667]] } })";
}

std::string replaced(std::string text, const std::string& what, const std::string& with) {
  auto pos = text.find(what);
  EXPECT_NE(pos, std::string::npos) << what;
  if (pos != std::string::npos) text.replace(pos, what.size(), with);
  return text;
}

// Expects the text to be rejected with (at least) one problem at `location` whose reason
// contains `reason_part`.
void expect_problem(const std::string& text, const std::string& location,
                    const std::string& reason_part) {
  auto r = parse_intervals(text);
  EXPECT_FALSE(r.value.has_value());
  EXPECT_FALSE(r.io_error);
  bool found = false;
  std::string all;
  for (const auto& p : r.problems) {
    all += "  " + p.location + ": " + p.reason + "\n";
    if (p.location == location && p.reason.find(reason_part) != std::string::npos) found = true;
  }
  EXPECT_TRUE(found) << "wanted '" << reason_part << "' at '" << location << "', got:\n" << all;
}

TEST(intervals_reader, accepts_the_valid_file_with_its_values) {
  auto r = parse_intervals(valid_text());
  ASSERT_TRUE(r.value) << (r.problems.empty() ? "" : r.problems[0].reason);
  const auto& f = *r.value;
  EXPECT_EQ(f.task, "handover");
  EXPECT_DOUBLE_EQ(f.dt, 0.02);
  ASSERT_EQ(f.tracks.size(), 2u);
  EXPECT_EQ(f.tracks[0].name, "truth");
  ASSERT_EQ(f.tracks[0].intervals.size(), 3u);
  EXPECT_EQ(f.tracks[0].intervals[0], (interval{"reach", 0, "right_hand", 0, 41, 1.0}));
  EXPECT_DOUBLE_EQ(f.tracks[0].intervals[1].confidence, 1.0);  // the default
  EXPECT_FALSE(f.tracks[0].intervals[2].stream.has_value());   // null
  EXPECT_FALSE(f.tracks[1].intervals[1].stream.has_value());   // absent
  EXPECT_DOUBLE_EQ(f.tracks[1].intervals[0].confidence, 0.5);
  ASSERT_EQ(f.belief_sets.size(), 1u);
  EXPECT_EQ(f.belief_sets[0].rows(), 3u);
  EXPECT_DOUBLE_EQ(f.belief_sets[0].at(1, 1), 0.2);
  EXPECT_EQ(f.belief_sets[0].end(), 3);
}

TEST(intervals_reader, rejects_invalid_json_with_line_and_column) {
  auto r = parse_intervals("{\n  \"format\": \"maherp.intervals\",\n  \"version\": 1,,\n}");
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].reason.find("line 3"), std::string::npos) << r.problems[0].reason;
}

TEST(intervals_reader, rejects_a_document_that_is_not_an_object) {
  expect_problem("[1, 2]", "", "must be a JSON object");
}

TEST(intervals_reader, rejects_another_format) {
  expect_problem(replaced(valid_text(), "maherp.intervals", "maherp.tables"), "/format",
                 "expected \"maherp.intervals\"");
}

TEST(intervals_reader, rejects_another_version) {
  expect_problem(replaced(valid_text(), "\"version\": 1", "\"version\": 3"), "/version",
                 "unsupported version 3");
}

TEST(intervals_reader, rejects_a_missing_required_field) {
  expect_problem(replaced(valid_text(), "\"task\": \"handover\",", ""), "",
                 "missing required field 'task'");
  expect_problem(replaced(valid_text(), "\"start\": 41, \"end\": 60 }", "\"start\": 41 }"),
                 "/tracks/0/intervals/1", "missing required field 'end'");
}

TEST(intervals_reader, rejects_unknown_fields_but_ignores_x_extensions) {
  expect_problem(replaced(valid_text(), "\"confidence\": 1.0", "\"confidnce\": 1.0"),
                 "/tracks/0/intervals/0/confidnce", "unknown field 'confidnce'");
  expect_problem(replaced(valid_text(), "\"task\":", "\"colour\": 3, \"task\":"), "/colour",
                 "unknown field");
  auto r = parse_intervals(replaced(valid_text(), "\"task\":", "\"x-seed\": 7, \"task\":"));
  EXPECT_TRUE(r.value) << (r.problems.empty() ? "" : r.problems[0].reason);
}

TEST(intervals_reader, reports_rule_violations_beside_unknown_fields) {
  auto r =
      parse_intervals(replaced(replaced(valid_text(), "\"confidence\": 1.0", "\"confidnce\": 1.0"),
                               "\"start\": 41, \"end\": 60", "\"start\": 41, \"end\": 40"));
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_EQ(r.problems[0].location, "/tracks/0/intervals/0/confidnce");
  EXPECT_EQ(r.problems[1].location, "/tracks/0/intervals/1/end");
  // A missing field is not also reported as a broken rule.
  auto missing =
      parse_intervals(replaced(valid_text(), "\"start\": 41, \"end\": 60 }", "\"start\": 41 }"));
  EXPECT_EQ(missing.problems.size(), 1u);
}

TEST(intervals_reader, rejects_duplicate_keys) {
  expect_problem(replaced(valid_text(), "\"start\": 41, \"end\": 60",
                          "\"start\": 41, \"end\": 60, \"end\": 61"),
                 "/tracks/0/intervals/1/end", "duplicate key 'end'");
}

TEST(intervals_reader, rejects_wrong_types) {
  expect_problem(replaced(valid_text(), "\"dt\": 0.02", "\"dt\": \"0.02\""), "/dt",
                 "must be a number");
  expect_problem(replaced(valid_text(), "\"label\": \"grasp\"", "\"label\": 3"),
                 "/tracks/0/intervals/1/label", "must be a string");
  expect_problem(replaced(valid_text(), "\"stream\": null", "\"stream\": 4"),
                 "/tracks/0/intervals/2/stream", "must be a string");
  expect_problem(replaced(valid_text(), "\"tracks\": [", "\"tracks\": \"none\", \"x-tracks\": ["),
                 "/tracks", "must be an array");
}

TEST(intervals_reader, rejects_end_not_after_start) {
  expect_problem(replaced(valid_text(), "\"start\": 41, \"end\": 60", "\"start\": 41, \"end\": 41"),
                 "/tracks/0/intervals/1/end", "end (41) must be greater than start (41)");
  expect_problem(replaced(valid_text(), "\"start\": 41, \"end\": 60", "\"start\": 41, \"end\": 12"),
                 "/tracks/0/intervals/1/end", "must be greater than start");
}

TEST(intervals_reader, rejects_non_integer_negative_and_huge_sample_indices) {
  expect_problem(replaced(valid_text(), "\"start\": 41,", "\"start\": 41.5,"),
                 "/tracks/0/intervals/1/start", "must be an integer, not a number 41.5");
  expect_problem(replaced(valid_text(), "\"start\": 41,", "\"start\": -3,"),
                 "/tracks/0/intervals/1/start", "-3 is below 0");
  expect_problem(replaced(valid_text(), "\"end\": 60 }", "\"end\": 18446744073709551615 }"),
                 "/tracks/0/intervals/1/end", "18446744073709551615 is above 1099511627776");
  expect_problem(
      replaced(valid_text(), "\"level\": 1, \"stream\": null", "\"level\": -1, \"stream\": null"),
      "/tracks/0/intervals/2/level", "-1 is below 0");
}

TEST(intervals_reader, rejects_confidence_outside_unit_interval) {
  expect_problem(replaced(valid_text(), "\"confidence\": 0.5", "\"confidence\": 1.5"),
                 "/tracks/1/intervals/0/confidence", "outside [0, 1]");
  expect_problem(replaced(valid_text(), "\"confidence\": 0.5", "\"confidence\": -0.01"),
                 "/tracks/1/intervals/0/confidence", "outside [0, 1]");
}

TEST(intervals_reader, rejects_non_positive_dt) {
  expect_problem(replaced(valid_text(), "\"dt\": 0.02", "\"dt\": 0"), "/dt", "positive");
  expect_problem(replaced(valid_text(), "\"dt\": 0.02", "\"dt\": -1"), "/dt", "positive");
}

TEST(intervals_reader, rejects_empty_names) {
  expect_problem(replaced(valid_text(), "\"task\": \"handover\"", "\"task\": \"\""), "/task",
                 "must not be empty");
  expect_problem(replaced(valid_text(), "\"name\": \"truth\"", "\"name\": \"\""), "/tracks/0/name",
                 "must not be empty");
  expect_problem(replaced(valid_text(), "\"label\": \"grasp\"", "\"label\": \"\""),
                 "/tracks/0/intervals/1/label", "must not be empty");
  expect_problem(replaced(valid_text(), "\"stream\": null", "\"stream\": \"\""),
                 "/tracks/0/intervals/2/stream", "must not be empty");
}

TEST(intervals_reader, rejects_duplicate_track_names) {
  expect_problem(replaced(valid_text(), "\"name\": \"inferred\"", "\"name\": \"truth\""),
                 "/tracks/1/name", "appears twice");
}

TEST(intervals_reader, accepts_an_empty_track_and_no_tracks) {
  auto r = parse_intervals(
      replaced(valid_text(),
               "\"intervals\": [ { \"label\": \"reach\", \"level\": 0, \"stream\": \"right_hand\", "
               "\"start\": 0, \"end\": 40, \"confidence\": 0.5 },\n                     { "
               "\"label\": \"give\", \"level\": 1, \"start\": 0, \"end\": 60 } ]",
               "\"intervals\": []"));
  ASSERT_TRUE(r.value) << (r.problems.empty() ? "" : r.problems[0].reason);
  EXPECT_TRUE(r.value->tracks[1].intervals.empty());
  auto none = parse_intervals(
      R"({"format": "maherp.intervals", "version": 1, "task": "t", "dt": 0.1, "tracks": []})");
  EXPECT_TRUE(none.value);
}

TEST(intervals_reader, rejects_beliefs_of_an_unknown_track) {
  expect_problem(replaced(valid_text(), "\"track\": \"inferred\"", "\"track\": \"guess\""),
                 "/beliefs/track", "no track named 'guess'");
}

TEST(intervals_reader, rejects_rows_that_do_not_sum_to_one) {
  expect_problem(replaced(valid_text(), "[0.8, 0.2]", "[0.8, 0.3]"), "/beliefs/values/1",
                 "sums to 1.1");
  // Within the tolerance: accepted.
  EXPECT_TRUE(parse_intervals(replaced(valid_text(), "[0.8, 0.2]", "[0.8, 0.2004]")).value);
}

TEST(intervals_reader, rejects_belief_values_outside_unit_interval) {
  expect_problem(replaced(valid_text(), "[0.8, 0.2]", "[1.2, -0.2]"), "/beliefs/values/1/0",
                 "not a probability");
}

TEST(intervals_reader, rejects_rows_of_the_wrong_length) {
  expect_problem(replaced(valid_text(), "[0.8, 0.2]", "[0.8, 0.1, 0.1]"), "/beliefs/values/1",
                 "has 3 values but there are 2 labels");
}

TEST(intervals_reader, rejects_beliefs_missing_a_label_of_the_track) {
  // "grasp" is shown by no interval of "inferred", "reach" is; drop "reach" from the header.
  expect_problem(replaced(replaced(valid_text(), "[\"reach\", \"grasp\"]", "[\"grasp\", \"idle\"]"),
                          "[0.9, 0.1], [0.8, 0.2], [0.333, 0.667]", "[0.9, 0.1]"),
                 "/beliefs/labels", "level-0 label 'reach' of track 'inferred' has no column");
}

TEST(intervals_reader, rejects_duplicate_or_no_belief_labels) {
  expect_problem(replaced(valid_text(), "[\"reach\", \"grasp\"]", "[\"reach\", \"reach\"]"),
                 "/beliefs/labels/1", "listed twice");
  expect_problem(replaced(replaced(valid_text(), "[\"reach\", \"grasp\"]", "[]"),
                          "[[0.9, 0.1], [0.8, 0.2], [0.333, 0.667]]", "[]"),
                 "/beliefs/labels", "at least one label");
}

TEST(intervals_reader, rejects_beliefs_without_rows) {
  expect_problem(replaced(valid_text(), "[[0.9, 0.1], [0.8, 0.2], [0.333, 0.667]]", "[]"),
                 "/beliefs/values", "at least one row");
}

TEST(intervals_reader, labels_list_must_cover_every_label) {
  std::string with_labels = replaced(
      valid_text(), "\"tracks\":", "\"labels\": [\"reach\", \"grasp\", \"give\"], \"tracks\":");
  auto ok = parse_intervals(with_labels);
  ASSERT_TRUE(ok.value);
  EXPECT_EQ(label_order(*ok.value), (std::vector<std::string>{"reach", "grasp", "give"}));
  expect_problem(replaced(with_labels, "\"grasp\", \"give\"]", "\"give\"]"),
                 "/tracks/0/intervals/1/label", "not in the file's \"labels\" list");
  expect_problem(replaced(with_labels, "\"grasp\", \"give\"]", "\"grasp\", \"grasp\", \"give\"]"),
                 "/labels/2", "listed twice");
}

TEST(intervals_reader, reads_an_array_of_belief_sets_per_stream) {
  std::string text = replaced(
      valid_text(), "\"beliefs\": { \"track\": \"inferred\",",
      "\"beliefs\": [ { \"track\": \"inferred\", \"stream\": \"left_hand\", \"labels\": "
      "[\"idle\"], "
      "\"start\": 0, \"values\": [[1]] }, { \"track\": \"inferred\", \"stream\": \"right_hand\",");
  text = replaced(text, "[0.333, 0.667]] } }", "[0.333, 0.667]] } ] }");
  auto r = parse_intervals(text);
  ASSERT_TRUE(r.value) << (r.problems.empty()
                               ? ""
                               : r.problems[0].location + " " + r.problems[0].reason);
  ASSERT_EQ(r.value->belief_sets.size(), 2u);
  EXPECT_EQ(r.value->belief_sets[0].stream, std::optional<std::string>("left_hand"));
  // Two sets for the same (track, stream) are one too many.
  expect_problem(replaced(text, "\"stream\": \"left_hand\"", "\"stream\": \"right_hand\""),
                 "/beliefs/1", "a second beliefs entry");
}

TEST(intervals_reader, locations_escape_json_pointer_characters) {
  expect_problem(replaced(valid_text(), "\"task\":", "\"a/b~c\": 1, \"task\":"), "/a~1b~0c",
                 "unknown field");
}

TEST(intervals_reader, stops_after_the_problem_cap) {
  std::string rows;
  for (int i = 0; i < 200; ++i) rows += (i ? ", " : "") + std::string("[0.5, 0.6]");
  auto r = parse_intervals(replaced(valid_text(), "[0.9, 0.1], [0.8, 0.2], [0.333, 0.667]", rows));
  ASSERT_EQ(r.problems.size(), intervals_max_problems + 1);
  EXPECT_NE(r.problems.back().reason.find("too many problems"), std::string::npos);
}

TEST(intervals_reader, missing_file_is_an_io_error) {
  auto r = read_intervals_file("/nonexistent/dir/file.json");
  EXPECT_TRUE(r.io_error);
  EXPECT_FALSE(r.value);
  ASSERT_EQ(r.problems.size(), 1u);
}

TEST(intervals_reader, never_throws_on_mutated_or_deep_input) {
  // Deep nesting, truncations and random byte flips of a valid file: problems, never a crash.
  EXPECT_FALSE(parse_intervals(std::string(100000, '[') + std::string(100000, ']')).value);
  EXPECT_FALSE(parse_intervals("").value);
  EXPECT_FALSE(parse_intervals("{\"dt\": 1e999}").value);
  const std::string base = valid_text();
  std::mt19937 rng(1);
  std::uniform_int_distribution<std::size_t> pos(0, base.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 2000; ++i) {
    std::string t = base;
    for (int k = 0; k < 3; ++k) t[pos(rng)] = static_cast<char>(byte(rng));
    if (i % 7 == 0) t.resize(pos(rng));
    auto r = parse_intervals(t);
    EXPECT_EQ(r.value.has_value(), r.problems.empty());
  }
}

TEST(intervals_writer, round_trips_and_is_deterministic) {
  auto r = parse_intervals(valid_text());
  ASSERT_TRUE(r.value);
  std::string once = write_intervals(*r.value);
  auto back = parse_intervals(once);
  ASSERT_TRUE(back.value) << (back.problems.empty() ? "" : back.problems[0].reason);
  EXPECT_EQ(*back.value, *r.value);
  EXPECT_EQ(write_intervals(*back.value), once);
  EXPECT_EQ(once.back(), '\n');
}

TEST(intervals_writer, writes_the_documented_layout) {
  intervals_file f;
  f.task = "t";
  f.dt = 0.5;
  f.tracks = {{"truth", {{"a", 0, "s", 0, 2, 1.0}, {"b", 1, std::nullopt, 0, 3, 0.25}}}};
  beliefs b;
  b.track = "truth";
  b.labels = {"a"};
  b.values = {1.0, 1.0};
  f.belief_sets = {b};
  const std::string expected = R"({
  "format": "maherp.intervals",
  "version": 1,
  "task": "t",
  "dt": 0.5,
  "tracks": [
    {
      "name": "truth",
      "intervals": [
        {"label": "a", "level": 0, "stream": "s", "start": 0, "end": 2, "confidence": 1.0},
        {"label": "b", "level": 1, "stream": null, "start": 0, "end": 3, "confidence": 0.25}
      ]
    }
  ],
  "beliefs": {
    "track": "truth",
    "labels": ["a"],
    "start": 0,
    "values": [
      [1.0],
      [1.0]
    ]
  }
}
)";
  EXPECT_EQ(write_intervals(f), expected);
  EXPECT_TRUE(validate_intervals(f).empty());
}

TEST(intervals_writer, round_trips_several_belief_sets_and_labels) {
  intervals_file f;
  f.task = "two \"hands\"";
  f.dt = 0.01;
  f.labels = std::vector<std::string>{"a", "b"};
  f.tracks = {{"inferred", {{"a", 0, "left", 0, 2, 0.1}, {"b", 0, "right", 0, 2, 0.9}}},
              {"empty", {}}};
  beliefs l{"inferred", "left", {"a", "b"}, 0, {0.25, 0.75, 0.5, 0.5}};
  beliefs r{"inferred", "right", {"b"}, 1, {1.0}};
  f.belief_sets = {l, r};
  ASSERT_TRUE(validate_intervals(f).empty());
  auto back = parse_intervals(write_intervals(f));
  ASSERT_TRUE(back.value) << (back.problems.empty() ? "" : back.problems[0].reason);
  EXPECT_EQ(*back.value, f);
}

TEST(intervals_validate, finds_problems_in_a_file_built_in_memory) {
  intervals_file f;
  f.task = "t";
  f.dt = 0.1;
  f.tracks = {{"truth", {{"a", 0, "s", 5, 5, 2.0}}}};
  auto problems = validate_intervals(f);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].location, "/tracks/0/intervals/0/end");
  EXPECT_EQ(problems[1].location, "/tracks/0/intervals/0/confidence");
}

TEST(label_order, is_first_appearance_without_a_labels_list) {
  auto r = parse_intervals(valid_text());
  ASSERT_TRUE(r.value);
  EXPECT_EQ(label_order(*r.value), (std::vector<std::string>{"reach", "grasp", "give"}));
}

}  // namespace
}  // namespace maherp::runtime
