// The tables' JSON form: round trip, byte-for-byte determinism, and one rejection per rule.
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "helpers.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::tables_test {
namespace {

using nlohmann::json;

TEST(tables_json, round_trip_gives_equal_tables_and_the_same_bytes) {
  auto t = tables_of(handover_task);
  const std::string text = runtime::write_tables(t);
  auto back = runtime::load_tables(text);
  ASSERT_TRUE(back.value) << back.problems.front().message();
  EXPECT_TRUE(*back.value == t);
  EXPECT_EQ(runtime::write_tables(*back.value), text);
  // Compiling again gives the same bytes.
  EXPECT_EQ(runtime::write_tables(tables_of(handover_task)), text);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.find('\r'), std::string::npos);
}

TEST(tables_json, carries_the_spec_fields) {
  auto doc = json::parse(runtime::write_tables(tables_of(handover_task)));
  EXPECT_EQ(doc["format"], "maherp.tables");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["task"], "handover");
  EXPECT_DOUBLE_EQ(doc["dt"].get<double>(), 0.02);
  const auto& reach = doc["labels"][0];
  EXPECT_EQ(reach["name"], "reach");
  EXPECT_EQ(reach["stream"], "right_hand");
  const auto& d = reach["duration"];
  EXPECT_EQ(d["pmf"].size(), d["max"].get<std::size_t>() - d["min"].get<std::size_t>() + 1);
  EXPECT_EQ(d["hazard"].size(), d["pmf"].size());
  EXPECT_TRUE(doc["labels"][5]["stream"].is_null());  // give
  const auto& s = doc["streams"][0];
  EXPECT_EQ(s["transitions"][0].size(), s["labels"].size() + 1);
  EXPECT_EQ(doc["admissible"]["masks"].size(), 6u);
  EXPECT_EQ(doc["admissible"]["masks"][0].size(), 6u);
  EXPECT_EQ(doc["composites"][0]["relations"].size(), 4u);
  EXPECT_EQ(doc["composites"][0]["slots"][0]["labels"][0], "reach");
}

struct rejection {
  const char* name;
  std::function<void(json&)> mutate;
  const char* location;
  const char* reason;  // a part of the message
};

class tables_loader : public ::testing::TestWithParam<rejection> {};

TEST_P(tables_loader, rejects_with_field_and_reason) {
  const auto& p = GetParam();
  json doc = json::parse(runtime::write_tables(tables_of(handover_task)));
  p.mutate(doc);
  auto r = runtime::load_tables(doc.dump());
  ASSERT_FALSE(r.value) << p.name;
  ASSERT_FALSE(r.problems.empty());
  EXPECT_EQ(r.problems.front().location, p.location) << r.problems.front().message();
  EXPECT_NE(r.problems.front().reason.find(p.reason), std::string::npos)
      << r.problems.front().message();
}

// Labels of the handover tables: 0 reach, 1 transport, 2 release, 3 grasp, 4 hold, 5 give.
const rejection rejections[] = {
    {"not_an_object", [](json& d) { d = json::array(); }, "", "must be an object"},
    {"other_format", [](json& d) { d["format"] = "maherp.intervals"; }, "/format",
     "not a tables file"},
    {"other_version", [](json& d) { d["version"] = 2; }, "/version", "version 1 only"},
    {"missing_field", [](json& d) { d.erase("dt"); }, "", "missing required field 'dt'"},
    {"missing_nested_field", [](json& d) { d["labels"][2]["duration"].erase("pmf"); },
     "/labels/2/duration", "missing required field 'pmf'"},
    {"unknown_field", [](json& d) { d["labels"][2]["colour"] = "red"; }, "/labels/2/colour",
     "unknown field 'colour'"},
    {"unknown_field_escaped", [](json& d) { d["source"]["a/~b"] = 1; }, "/source/a~1~0b",
     "unknown field 'a/~b'"},
    {"not_a_boolean", [](json& d) { d["composites"][0]["closed"] = 1; }, "/composites/0/closed",
     "must be true or false, not an integer"},
    {"fraction_for_integer", [](json& d) { d["labels"][0]["duration"]["min"] = 1.5; },
     "/labels/0/duration/min", "must be an integer, not a number"},
    {"wrong_type", [](json& d) { d["dt"] = "0.02"; }, "/dt", "must be a number"},
    {"dt_not_positive", [](json& d) { d["dt"] = -0.02; }, "/dt", "not a positive duration"},
    {"bad_hash", [](json& d) { d["source"]["fnv1a64"] = "xyz"; }, "/source/fnv1a64", "hex"},
    {"label_index", [](json& d) { d["labels"][1]["index"] = 4; }, "/labels/1/index", "position 1"},
    {"duplicate_label", [](json& d) { d["labels"][1]["name"] = "reach"; }, "/labels/1/name",
     "listed twice"},
    {"unknown_stream", [](json& d) { d["labels"][0]["stream"] = "nose"; }, "/labels/0/stream",
     "not a stream"},
    {"level_out_of_range", [](json& d) { d["labels"][0]["level"] = 7; }, "/labels/0/level",
     "above"},
    {"composite_on_stream", [](json& d) { d["labels"][5]["stream"] = "left_hand"; },
     "/labels/5/stream", "no stream"},
    {"min_below_one", [](json& d) { d["labels"][4]["duration"]["min"] = 0; },
     "/labels/4/duration/min", "below 1"},
    {"max_below_min", [](json& d) { d["labels"][4]["duration"]["max"] = 3; },
     "/labels/4/duration/max", "below"},
    {"pmf_size", [](json& d) { d["labels"][0]["duration"]["pmf"].erase(0); },
     "/labels/0/duration/pmf", "entries"},
    {"negative_probability", [](json& d) { d["labels"][0]["duration"]["pmf"][3] = -0.1; },
     "/labels/0/duration/pmf/3", "negative"},
    {"probability_above_one", [](json& d) { d["labels"][0]["duration"]["pmf"][3] = 1.5; },
     "/labels/0/duration/pmf/3", "above 1"},
    {"pmf_sum",
     [](json& d) {
       for (auto& p : d["labels"][0]["duration"]["pmf"]) p = p.get<double>() * 0.5;
     },
     "/labels/0/duration/pmf", "sums to"},
    {"infinite_number", [](json& d) { d["labels"][0]["duration"]["pmf"][3] = 1e308 * 10; },
     "/labels/0/duration/pmf/3", "must be a number"},
    {"survival_inconsistent", [](json& d) { d["labels"][0]["duration"]["survival"][2] = 0.5; },
     "/labels/0/duration/survival/2", "P(D >="},
    {"hazard_out_of_range", [](json& d) { d["labels"][0]["duration"]["hazard"][2] = 1.5; },
     "/labels/0/duration/hazard/2", "outside [0, 1]"},
    {"hazard_last_not_one",
     [](json& d) {
       auto& h = d["labels"][0]["duration"]["hazard"];
       h[h.size() - 1] = 0.999;
     },
     "/labels/0/duration/hazard/90", "exactly 1"},
    {"hazard_inconsistent", [](json& d) { d["labels"][0]["duration"]["hazard"][5] = 0.5; },
     "/labels/0/duration/hazard/5", "p(d) / S(d)"},
    {"initial_size", [](json& d) { d["streams"][0]["initial"].erase(0); }, "/streams/0/initial",
     "entries"},
    {"initial_sum", [](json& d) { d["streams"][0]["initial"][1] = 0.5; }, "/streams/0/initial",
     "sums to"},
    {"rows_count", [](json& d) { d["streams"][0]["transitions"].erase(0); },
     "/streams/0/transitions", "rows"},
    {"row_size", [](json& d) { d["streams"][0]["transitions"][1].erase(0); },
     "/streams/0/transitions/1", "entries"},
    {"row_sum", [](json& d) { d["streams"][0]["transitions"][1][4] = 0.5; },
     "/streams/0/transitions/1", "sums to"},
    {"stream_unknown_label", [](json& d) { d["streams"][0]["labels"][0] = "wave"; },
     "/streams/0/labels/0", "not a label"},
    {"stream_foreign_label", [](json& d) { d["streams"][0]["labels"][0] = "hold"; },
     "/streams/0/labels/0", "not a level-0 label of stream"},
    {"admissible_names", [](json& d) { d["admissible"]["labels"][2] = "grasp"; },
     "/admissible/labels/2", "is"},
    {"masks_rows", [](json& d) { d["admissible"]["masks"].erase(0); }, "/admissible/masks", "rows"},
    {"masks_row_size", [](json& d) { d["admissible"]["masks"][2].erase(0); }, "/admissible/masks/2",
     "entries"},
    {"mask_range", [](json& d) { d["admissible"]["masks"][1][2] = 8192; }, "/admissible/masks/1/2",
     "8191"},
    {"mask_not_symmetric", [](json& d) { d["admissible"]["masks"][0][4] = 1; },
     "/admissible/masks/4/0", "converse-symmetric"},
    {"soft_confidence", [](json& d) { d["admissible"]["soft"][0]["confidence"] = 1.0; },
     "/admissible/soft/0/confidence", "(0.5, 1)"},
    {"composite_slot_level", [](json& d) { d["composites"][0]["slots"][1]["labels"][0] = "give"; },
     "/composites/0/slots/1/labels/0", "level"},
    {"composite_diagonal", [](json& d) { d["composites"][0]["relations"][1][1] = 8191; },
     "/composites/0/relations/1/1", "equals"},
    {"composite_not_symmetric", [](json& d) { d["composites"][0]["relations"][0][1] = 1; },
     "/composites/0/relations/1/0", "converse-symmetric"},
    {"composite_relations_size", [](json& d) { d["composites"][0]["relations"].erase(0); },
     "/composites/0/relations", "rows"},
    {"composite_duration", [](json& d) { d["composites"][0]["duration"]["max"] = 301; },
     "/composites/0/duration", "differs"},
    {"level_numbering", [](json& d) { d["levels"][1]["index"] = 3; }, "/levels/1/index",
     "numbered"},
    {"level_labels", [](json& d) { d["levels"][0]["labels"].erase(0); }, "/levels/0/labels",
     "index order"},
    {"predictor_kind",
     [](json& d) {
       d["predictors"] = json::array({json{{"kind", "oracle"},
                                           {"path", "x"},
                                           {"written_path", "x"},
                                           {"labels", {"reach"}},
                                           {"window", nullptr},
                                           {"horizon", nullptr}}});
     },
     "/predictors/0/kind", "motion"},
    {"motion_for_composite",
     [](json& d) {
       d["predictors"] = json::array({json{{"kind", "motion"},
                                           {"path", "x"},
                                           {"written_path", "x"},
                                           {"labels", {"give"}},
                                           {"window", nullptr},
                                           {"horizon", nullptr}}});
     },
     "/predictors/0/labels/0", "level-0"},
};

INSTANTIATE_TEST_SUITE_P(rules, tables_loader, ::testing::ValuesIn(rejections),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(tables_json, rejects_text_that_is_not_json) {
  const std::string text = runtime::write_tables(tables_of(handover_task));
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, text.size() / 3, text.size() - 3}) {
    auto r = runtime::load_tables(std::string_view(text).substr(0, cut));
    ASSERT_FALSE(r.value);
    EXPECT_EQ(r.problems.front().location, "");
    EXPECT_NE(r.problems.front().reason.find("not valid JSON"), std::string::npos)
        << r.problems.front().reason;
  }
  auto nan = runtime::load_tables(R"({"format": "maherp.tables", "version": 1, "dt": NaN})");
  ASSERT_FALSE(nan.value);
  EXPECT_NE(nan.problems.front().reason.find("not valid JSON"), std::string::npos);
}

TEST(tables_json, reports_every_structural_problem_at_once) {
  json doc = json::parse(runtime::write_tables(tables_of(handover_task)));
  doc["dt"] = "fast";
  doc["labels"][1]["level"] = "one";
  doc["streams"][0]["transitions"][1].erase(0);
  doc["composites"][0]["x-note"] = "extensions are ignored";
  auto r = runtime::load_tables(doc.dump());
  ASSERT_FALSE(r.value);
  ASSERT_EQ(r.problems.size(), 3u);
  EXPECT_EQ(r.problems[0].location, "/dt");
  EXPECT_EQ(r.problems[1].location, "/labels/1/level");
  EXPECT_EQ(r.problems[2].location, "/streams/0/transitions/1");
  EXPECT_NE(r.problems[2].reason.find("entries"), std::string::npos) << r.problems[2].reason;
}

TEST(tables_json, an_unreadable_label_name_is_reported_once) {
  json doc = json::parse(runtime::write_tables(tables_of(handover_task)));
  doc["labels"][1]["name"] = 7;  // "transport", named again by its stream and composites
  auto r = runtime::load_tables(doc.dump());
  ASSERT_EQ(r.problems.size(), 1u) << r.problems.back().message();
  EXPECT_EQ(r.problems.front().location, "/labels/1/name");
  EXPECT_NE(r.problems.front().reason.find("must be a string, not an integer"), std::string::npos);
}

TEST(tables_json, rejects_duplicate_keys_and_locates_syntax_errors) {
  std::string text = runtime::write_tables(tables_of(handover_task));
  // The first "min" of label 0's duration given twice.
  const auto pos = text.find("\"min\": ");
  ASSERT_NE(pos, std::string::npos);
  std::string twice = text;
  twice.insert(pos, "\"min\": 2, ");
  auto dup = runtime::load_tables(twice);
  ASSERT_FALSE(dup.value);
  EXPECT_EQ(dup.problems.front().location, "/labels/0/duration/min")
      << dup.problems.front().message();
  EXPECT_NE(dup.problems.front().reason.find("duplicate key 'min'"), std::string::npos);

  auto broken = runtime::load_tables("{\n  \"format\": \"maherp.tables\",\n  \"version\" 1\n}");
  ASSERT_FALSE(broken.value);
  EXPECT_NE(broken.problems.front().reason.find("line 3, column 13"), std::string::npos)
      << broken.problems.front().reason;
}

TEST(tables_json, missing_file_is_an_io_error) {
  auto r = runtime::load_tables_file("/nonexistent/tables.json");
  EXPECT_TRUE(r.io_error);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems.front().reason.find("cannot read '/nonexistent/tables.json'"),
            std::string::npos);
  EXPECT_FALSE(r.value);
}

TEST(tables_json, validate_catches_what_lowering_must_never_produce) {
  auto t = tables_of(handover_task);
  t.labels[0].duration.hazard.back() = 0.5;
  auto p = runtime::validate_tables(t);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->location, "/labels/0/duration/hazard/90");
}

}  // namespace
}  // namespace maherp::tables_test
