// The composite consistency pass: verdicts, minimal explanations located in the source, hull bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <set>
#include <thread>

#include "maherp/compiler/check.hpp"

namespace c = maherp::compiler;
namespace g = maherp::grammar;

namespace {

struct result {
  g::source_manager sources;
  g::diagnostic_sink sink;
  std::optional<c::model> m;
  const g::diagnostic* find(const std::string& code) const {
    for (const auto& d : sink.all())
      if (d.code == code) return &d;
    return nullptr;
  }
  std::string text(g::span s) const { return sources.get(0).text().substr(s.begin, s.end - s.begin); }
  // The source texts of the primary location and every located note.
  std::set<std::string> blamed(const g::diagnostic& d) const {
    std::set<std::string> out{text(d.where)};
    for (const auto& n : d.notes)
      if (n.has_location) out.insert(text(n.where));
    return out;
  }
};

std::unique_ptr<result> run(const std::string& body) {
  auto r = std::make_unique<result>();
  const auto& src = r->sources.add("t.task", "task t {\n sampling 100 Hz;\n" + body + "\n}\n");
  r->m = c::parse_and_check(src, r->sink, {}).checked;
  return r;
}

const std::string movements =
    "level 0 m { label a, b, p, q duration within [1 s, 3 s]; }\n"
    "transitions { initial : a 1; a -> b 1; b -> p 1; p -> q 1; q -> end 1; }\n";

}  // namespace

TEST(consistency, a_cycle_is_explained_by_exactly_its_constraints) {
  auto r = run(movements +
               "level 1 h { composite give { r: a; g: b; x: p; y: q; r before g; x meets y; g meets x; x before r; } }");
  const auto* d = r->find("E0301");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(r->blamed(*d), (std::set<std::string>{"r before g;", "g meets x;", "x before r;"}));
  EXPECT_EQ(r->text(d->where), "r before g;");  // the first of them in the source
}

TEST(consistency, the_explanation_does_not_depend_on_the_order_of_constraints) {
  std::vector<std::string> cs = {"r before g;", "g meets x;", "x before r;", "x meets y;"};
  std::set<std::string> first;
  std::sort(cs.begin(), cs.end());
  int runs = 0;
  do {
    std::string body = movements + "level 1 h { composite give { r: a; g: b; x: p; y: q; ";
    for (const auto& k : cs) body += k + " ";
    body += "} }";
    auto r = run(body);
    const auto* d = r->find("E0301");
    ASSERT_NE(d, nullptr);
    if (first.empty()) first = r->blamed(*d);
    EXPECT_EQ(r->blamed(*d), first);
  } while (std::next_permutation(cs.begin(), cs.end()) && ++runs < 40);
}

TEST(consistency, durations_that_do_not_fit_the_hull_are_a_metric_conflict) {
  // three slots that must be sequential, each at least 1 s, inside a composite bounded by 2.5 s
  // (any two of them fit; all three do not)
  auto r = run(movements +
               "level 1 h { composite seq { x: a; y: b; z: p; x before y; y before z; duration within [0.5 s, 2.5 s]; "
               "} }");
  const auto* d = r->find("E0313");
  ASSERT_NE(d, nullptr);
  auto blamed = r->blamed(*d);
  EXPECT_TRUE(blamed.count("x before y;"));
  EXPECT_TRUE(blamed.count("y before z;"));
  EXPECT_TRUE(blamed.count("duration within [0.5 s, 2.5 s];"));
  EXPECT_TRUE(blamed.count("within [1 s, 3 s]"));
  EXPECT_EQ(r->find("E0301"), nullptr);
}

TEST(consistency, consistent_composites_get_a_witness_and_hull_bounds) {
  auto r = run(movements + "level 1 h { composite two { x: a; y: b; x meets y; } }");
  ASSERT_TRUE(r->m);
  EXPECT_FALSE(r->sink.has_errors());
  const auto& cm = r->m->composites[0];
  ASSERT_TRUE(cm.consistent);
  ASSERT_EQ(cm.witness.size(), 2u);
  EXPECT_EQ(cm.witness[0].second, cm.witness[1].first);  // meets: shared endpoint
  EXPECT_GE(cm.witness[0].second - cm.witness[0].first, 100);
  // two movements of 1..3 s each, one after the other: 2 s .. 6 s
  EXPECT_EQ(cm.hull_min, 200);
  EXPECT_EQ(cm.hull_max, 600);
  ASSERT_EQ(cm.closed.size(), 4u);
}

TEST(consistency, hull_bounds_propagate_to_the_level_above) {
  auto r = run(movements +
               "level 1 h { composite two { x: a; y: b; x meets y; } }\n"
               "level 2 k { composite short { t: two; duration within [0.5 s, 1.5 s]; } }");
  const auto* d = r->find("E0313");
  ASSERT_NE(d, nullptr) << "a 2 s composite cannot fit in 1.5 s";
}

TEST(consistency, admissible_and_composition_rules_take_part) {
  auto r = run("streams l; level 0 m { label a, b on l duration within [1 s, 3 s]; }\n"
               "transitions { initial : a 1; a -> b 1; b -> end 1; }\n"
               "admissible { a, b : before | meets; }\n"
               "level 1 h { composite c { x: a; y: b; y before x; } }");
  const auto* d = r->find("E0301");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(r->blamed(*d), (std::set<std::string>{"y before x;", "a, b : before | meets;"}));
}

TEST(consistency, a_soft_rule_no_scenario_satisfies_gets_a_warning) {
  auto r = run(movements +
               "admissible { a, b : during confidence 0.8; }\n"
               "level 1 h { composite c { x: a; y: b; x before y; } }");
  EXPECT_FALSE(r->sink.has_errors());
  EXPECT_NE(r->find("W0315"), nullptr);
}

namespace {

// Ten slots of one second each that must not overlap, inside a hull of at most nine seconds:
// inconsistent, but the unlimited search has to rule out the orders one by one (minutes).
std::string ten_disjoint_slots_in_nine_seconds() {
  std::string body =
      "level 0 m { label a duration exactly(1 s); }\n"
      "transitions { initial : a 1; a -> a 0.5 | end 0.5; }\n"
      "level 1 h { composite c {";
  for (int i = 0; i < 10; ++i) body += " s" + std::to_string(i) + ": a;";
  for (int i = 0; i < 10; ++i)
    for (int j = i + 1; j < 10; ++j) body += " s" + std::to_string(i) + " before | after s" + std::to_string(j) + ";";
  return body + " duration within [1 s, 9 s]; } }";
}

}  // namespace

TEST(consistency, a_cancelled_pass_throws_and_reports_nothing_from_the_search) {
  g::source_manager sources;
  const auto& src =
      sources.add("t.task", "task t {\n sampling 100 Hz;\n" + ten_disjoint_slots_in_nine_seconds() + "\n}\n");
  std::atomic<bool> cancel{false};
  c::check_options o;
  o.budget.search_nodes = 0;  // unlimited: only the flag can end the search early
  o.cancel = &cancel;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    cancel = true;
  });
  g::diagnostic_sink sink;
  EXPECT_THROW(c::parse_and_check(src, sink, o), c::cancelled);
  canceller.join();
  for (const auto& d : sink.all()) EXPECT_NE(d.code.substr(0, 3), "E03") << d.code;
  EXPECT_EQ(sink.all().size(), 0u);
}

TEST(consistency, a_cancel_flag_left_clear_changes_nothing) {
  auto plain = run(movements + "level 1 h { composite give { r: a; g: b; r before g; g before r; } }");
  g::source_manager sources;
  const auto& src = sources.add(
      "t.task", "task t {\n sampling 100 Hz;\n" + movements +
                    "level 1 h { composite give { r: a; g: b; r before g; g before r; } }" + "\n}\n");
  std::atomic<bool> cancel{false};
  c::check_options o;
  o.cancel = &cancel;
  g::diagnostic_sink sink;
  c::parse_and_check(src, sink, o);
  ASSERT_NE(plain->find("E0301"), nullptr);
  ASSERT_EQ(sink.all().size(), plain->sink.all().size());
  for (std::size_t k = 0; k < sink.all().size(); ++k) EXPECT_EQ(sink.all()[k].message, plain->sink.all()[k].message);
}
