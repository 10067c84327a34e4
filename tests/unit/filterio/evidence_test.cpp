// The evidence CSV: every rejection located by line and column, and a byte-exact round trip.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "maherp/runtime/evidence.hpp"
#include "small_tables.hpp"

namespace rt = maherp::runtime;
using namespace maherp::filterio_test;

namespace {

// Streams hand (reach, grasp) and eye (look); a composite `take` on level 1.
rt::tables evidence_tables() {
  auto t = make_tables({"hand", "eye"},
                       {{"reach", 0, 1, {1.0}}, {"grasp", 0, 1, {1.0}}, {"look", 1, 1, {1.0}}},
                       {{0.5, 0.5}, {1.0}}, {{0, 1, 0, 0, 0, 1}, {0, 1}});
  rt::label_table take;
  take.name = "take";
  take.level = 1;
  take.composite = 0;
  take.duration.pmf = {1.0};
  rt::derive_duration(take.duration);
  t.labels.push_back(take);
  t.admissible.masks.assign(16, rt::all_relations);
  return t;
}

// The single problem of a parse that must fail once.
rt::problem only_problem(const std::string& csv) {
  auto r = rt::parse_evidence(csv, evidence_tables());
  EXPECT_FALSE(r.value.has_value());
  EXPECT_EQ(r.problems.size(), 1u) << csv;
  return r.problems.empty() ? rt::problem{} : r.problems.front();
}

void expect_problem(const std::string& csv, int line, int column, const std::string& words) {
  auto p = only_problem(csv);
  EXPECT_EQ(p.line, line) << p.reason;
  EXPECT_EQ(p.column, column) << p.reason;
  EXPECT_NE(p.reason.find(words), std::string::npos) << p.reason;
}

const double neg_inf = -std::numeric_limits<double>::infinity();

}  // namespace

TEST(evidence, reads_columns_in_any_order_into_table_label_order) {
  auto r = rt::parse_evidence("t,look,grasp,reach\n0,-1,-2,-3\n1,0,-inf,-0.5\n",
                              evidence_tables());
  ASSERT_TRUE(r.value) << r.problems.front().reason;
  const auto& e = *r.value;
  EXPECT_EQ(e.samples(), 2);
  EXPECT_EQ(e.label_count, 4u);
  // Table order: reach, grasp, look, take (the composite's entry is 0).
  EXPECT_EQ(std::vector<double>(e.row(0).begin(), e.row(0).end()),
            (std::vector<double>{-3, -2, -1, 0}));
  EXPECT_EQ(e.row(1)[0], -0.5);
  EXPECT_EQ(e.row(1)[1], neg_inf);
  EXPECT_EQ(e.row(1)[2], 0.0);
}

TEST(evidence, crlf_bom_spaces_and_no_final_newline) {
  auto r = rt::parse_evidence("\xEF\xBB\xBFt, reach ,grasp,look\r\n0, -1 ,-2,-Infinity\r\n1,0,0,0",
                              evidence_tables());
  ASSERT_TRUE(r.value) << r.problems.front().reason;
  EXPECT_EQ(r.value->samples(), 2);
  EXPECT_EQ(r.value->row(0)[0], -1.0);
  EXPECT_EQ(r.value->row(0)[2], neg_inf);
}

TEST(evidence, rejects_an_empty_file_and_a_header_without_rows) {
  auto p = only_problem("");
  EXPECT_EQ(p.line, 0);
  EXPECT_NE(p.reason.find("empty"), std::string::npos);
  expect_problem("t,reach,grasp,look\n", 2, 1, "no samples");
}

TEST(evidence, rejects_bad_headers) {
  expect_problem("t,reach,grasp,look,wave\n0,0,0,0,0\n", 1, 20, "unknown label 'wave'");
  expect_problem("t,reach,grasp\n0,0,0\n", 1, 14, "no column for level-0 label 'look'");
  expect_problem("t,reach,grasp,look,reach\n0,0,0,0,0\n", 1, 20,
                 "second column (the first is at column 3)");
  expect_problem("t,reach,grasp,look,take\n0,0,0,0,0\n", 1, 20, "'take' is a composite");
  expect_problem("time,reach,grasp,look\n0,0,0,0\n", 1, 1, "first column must be 't'");
  expect_problem("t,reach,,grasp,look\n0,0,0,0,0\n", 1, 9, "empty column name");
}

TEST(evidence, rejects_bad_values) {
  const std::string h = "t,reach,grasp,look\n";
  expect_problem(h + "0,0,abc,0\n", 2, 5, "'abc' is not a number; write a decimal number or -inf (column 'grasp')");
  expect_problem(h + "0,0,nan,0\n", 2, 5, "NaN");
  expect_problem(h + "0,0,0,-nan\n", 2, 7, "NaN");
  expect_problem(h + "0,inf,0,0\n", 2, 3, "+infinity");
  expect_problem(h + "0,+inf,0,0\n", 2, 3, "+infinity");
  expect_problem(h + "0,0,,0\n", 2, 5, "empty value");
  expect_problem(h + "0,1e999,0,0\n", 2, 3, "outside the range");
  expect_problem(h + "0,0x10,0,0\n", 2, 3, "not a number");
  expect_problem(h + "0,infinite,0,0\n", 2, 3, "not a number");
}

TEST(evidence, rejects_bad_sample_indices) {
  const std::string h = "t,reach,grasp,look\n";
  expect_problem(h + "1,0,0,0\n", 2, 1, "t = 0 is missing");
  expect_problem(h + "0,0,0,0\n3,0,0,0\n", 3, 1, "t = 1 .. 2 are missing");
  expect_problem(h + "0,0,0,0\n0,0,0,0\n", 3, 1, "t = 0 is repeated");
  expect_problem(h + "0,0,0,0\n1,0,0,0\n0,0,0,0\n", 4, 1, "out of order");
  expect_problem(h + "x,0,0,0\n", 2, 1, "not a sample index");
  expect_problem(h + "-1,0,0,0\n", 2, 1, "not a sample index");
  expect_problem(h + "0.5,0,0,0\n", 2, 1, "not a sample index");
}

TEST(evidence, rejects_wrong_field_counts_and_empty_lines) {
  const std::string h = "t,reach,grasp,look\n";
  expect_problem(h + "0,0,0\n", 2, 6, "3 fields, but the header has 4");
  expect_problem(h + "0,0,0,0,0\n", 2, 9, "5 fields");
  expect_problem(h + "0,0,0,0\n\n1,0,0,0\n", 3, 1, "empty line");
  // A short row still counts as its sample: the next row's t is not reported missing.
  expect_problem(h + "0,0,0,0\n1,0,0\n2,0,0,0\n", 3, 6, "3 fields");
}

TEST(evidence, collects_every_problem_with_its_location) {
  auto r = rt::parse_evidence("t,reach,wave,grasp\n0,x,0,0\n2,0,0,nan\n", evidence_tables());
  ASSERT_FALSE(r.value);
  ASSERT_EQ(r.problems.size(), 5u);
  EXPECT_EQ((std::pair{r.problems[0].line, r.problems[0].column}), (std::pair{1, 9}));   // wave
  EXPECT_EQ((std::pair{r.problems[1].line, r.problems[1].column}), (std::pair{1, 19}));  // look
  EXPECT_EQ((std::pair{r.problems[2].line, r.problems[2].column}), (std::pair{2, 3}));   // x
  EXPECT_EQ((std::pair{r.problems[3].line, r.problems[3].column}), (std::pair{3, 1}));   // t
  EXPECT_EQ((std::pair{r.problems[4].line, r.problems[4].column}), (std::pair{3, 7}));   // nan
  EXPECT_EQ(rt::format_problem("E.csv", r.problems[2]),
            "E.csv:2:3: 'x' is not a number; write a decimal number or -inf (column 'reach')");
}

TEST(evidence, stops_after_the_problem_limit) {
  std::string csv = "t,reach,grasp,look\n";
  for (int i = 0; i < 200; ++i) csv += fmt::format("{},x,0,0\n", i);
  auto r = rt::parse_evidence(csv, evidence_tables());
  EXPECT_EQ(r.problems.size(), rt::evidence_max_problems);
  EXPECT_NE(r.problems.back().reason.find("too many"), std::string::npos);
}

TEST(evidence, writer_round_trips_byte_for_byte) {
  const auto t = evidence_tables();
  rt::evidence_table e;
  e.label_count = 4;
  e.values = {-0.1, neg_inf, -1e-300, 0, 0.3333333333333333, -12345.678, -0.0, 0};
  const std::string text = rt::write_evidence(t, e);
  EXPECT_EQ(text,
            "t,reach,grasp,look\n0,-0.1,-inf,-1e-300\n1,0.3333333333333333,-12345.678,-0\n");
  auto back = rt::parse_evidence(text, t);
  ASSERT_TRUE(back.value);
  EXPECT_EQ(*back.value, e);
  EXPECT_EQ(rt::write_evidence(t, *back.value), text);
}

TEST(evidence, source_over_a_table) {
  auto r = rt::parse_evidence("t,reach,grasp,look\n0,-1,-2,-3\n", evidence_tables());
  ASSERT_TRUE(r.value);
  rt::evidence_table_source src(*r.value);
  std::vector<double> out(4, 9.0);
  EXPECT_TRUE(src.evidence_at(0, out));
  EXPECT_EQ(out, (std::vector<double>{-1, -2, -3, 0}));
  EXPECT_FALSE(src.evidence_at(1, out));
  EXPECT_FALSE(src.evidence_at(-1, out));
}

TEST(evidence, unreadable_file_is_an_io_error) {
  auto r = rt::read_evidence_file("/nonexistent/evidence.csv", evidence_tables());
  EXPECT_TRUE(r.io_error);
  EXPECT_FALSE(r.value);
}
