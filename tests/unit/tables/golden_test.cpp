// Golden tables: every bundled task (tasks/*.task) and every fixture in tests/lowering/ compiles to
// exactly its expected JSON. MAHERP_UPDATE_GOLDEN=1 rewrites the expected files (review the diff);
// under CI (CI=true) the switch, set at all, fails the test instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "helpers.hpp"
#include "maherp/runtime/tables_json.hpp"
#include "../test_files.hpp"

namespace maherp::tables_test {
namespace {

namespace fs = std::filesystem;

using maherp::test::slurp;

// (task, expected tables), paths relative to the source root, in a fixed order.
std::vector<std::pair<fs::path, fs::path>> golden_cases() {
  const fs::path root = MAHERP_SOURCE_DIR;
  std::vector<std::pair<fs::path, fs::path>> out;
  for (const auto& [dir, expected_dir] :
       {std::pair{fs::path("tasks"), fs::path("tests/lowering/tasks")},
        std::pair{fs::path("tests/lowering"), fs::path("tests/lowering")}}) {
    if (!fs::is_directory(root / dir)) continue;
    for (const auto& e : fs::directory_iterator(root / dir)) {
      if (e.path().extension() != ".task") continue;
      out.emplace_back(dir / e.path().filename(),
                       expected_dir / (e.path().stem().string() + ".tables.json"));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(golden, every_task_compiles_to_its_expected_tables) {
  const fs::path root = MAHERP_SOURCE_DIR;
  const char* update_switch = std::getenv("MAHERP_UPDATE_GOLDEN");
  const char* ci = std::getenv("CI");
  if (update_switch && ci && std::string(ci) == "true")
    FAIL() << "MAHERP_UPDATE_GOLDEN is set while CI=true: CI compares with the golden tables, it "
              "never rewrites them; unset MAHERP_UPDATE_GOLDEN";
  const bool update = update_switch && std::string(update_switch) == "1";
  // Paths in the tables (the source file, predictor paths) are relative to the source root.
  struct restore_cwd {
    fs::path saved = fs::current_path();
    ~restore_cwd() { fs::current_path(saved); }
  } guard;
  fs::current_path(root);
  auto cases = golden_cases();
  EXPECT_GE(cases.size(), 2u);
  for (const auto& [task, expected] : cases) {
    SCOPED_TRACE(task.string());
    auto c = compile_text(slurp(task), task.generic_string(), task.parent_path().generic_string());
    ASSERT_TRUE(c.tables) << "the task has errors: " << c.codes();
    const std::string text = runtime::write_tables(*c.tables);
    // Whatever the golden says, the tables must load back to themselves.
    auto back = runtime::load_tables(text);
    ASSERT_TRUE(back.value) << back.problems.front().message();
    EXPECT_TRUE(*back.value == *c.tables);
    if (update) {
      fs::create_directories(expected.parent_path());
      std::ofstream(expected, std::ios::binary) << text;
      continue;
    }
    ASSERT_TRUE(fs::exists(expected))
        << expected << " is missing; run with MAHERP_UPDATE_GOLDEN=1 to create it";
    EXPECT_TRUE(slurp(expected) == text)
        << task << " no longer compiles to " << expected
        << "; if the change is intended, rerun with MAHERP_UPDATE_GOLDEN=1 and "
           "review the diff";
  }
}

// Hand-computed values that each golden file must hold, independently of how it was written: the
// golden is read back and its fields compared with closed forms and with the tasks' own numbers.
runtime::tables golden(const std::string& path) {
  auto r = runtime::load_tables(slurp(fs::path(MAHERP_SOURCE_DIR) / path));
  EXPECT_TRUE(r.value) << path << ": " << r.error();
  return r.value ? *r.value : runtime::tables{};
}

const runtime::duration_table& duration_of(const runtime::tables& t, const char* label) {
  const auto k = t.find_label(label);
  EXPECT_TRUE(k.has_value()) << label;
  return t.labels[static_cast<std::size_t>(k.value_or(0))].duration;
}

// p(next | from) on `stream`, `to` a label name or "end".
double transition(const runtime::tables& t, const char* stream, const char* from, const char* to) {
  for (const auto& s : t.streams) {
    if (s.name != stream) continue;
    const auto index = [&](const char* name) -> std::size_t {
      if (std::string(name) == "end") return s.labels.size();
      const auto k = t.find_label(name);
      const auto it = std::find(s.labels.begin(), s.labels.end(), k.value_or(-1));
      EXPECT_NE(it, s.labels.end()) << name;
      return static_cast<std::size_t>(it - s.labels.begin());
    };
    return s.transition(index(from), index(to));
  }
  ADD_FAILURE() << "no stream " << stream;
  return -1;
}

double initial(const runtime::tables& t, const char* stream, const char* label) {
  for (const auto& s : t.streams)
    if (s.name == stream)
      for (std::size_t k = 0; k < s.labels.size(); ++k)
        if (s.labels[k] == t.find_label(label)) return s.initial[k];
  ADD_FAILURE() << stream << " " << label;
  return -1;
}

// The language's discretisation: p(d) is the mass on ((d - 0.5) dt, (d + 0.5) dt], renormalised
// over the table's support. `cdf` is the distribution's in seconds.
template <class Cdf>
void expect_discretised(const runtime::duration_table& d, double dt, Cdf cdf, const char* what) {
  double total = 0;
  for (int k = d.min; k <= d.max; ++k) total += cdf((k + 0.5) * dt) - cdf((k - 0.5) * dt);
  ASSERT_EQ(d.pmf.size(), static_cast<std::size_t>(d.max - d.min + 1)) << what;
  for (int k = d.min; k <= d.max; ++k) {
    const double want = (cdf((k + 0.5) * dt) - cdf((k - 0.5) * dt)) / total;
    EXPECT_NEAR(d.pmf[static_cast<std::size_t>(k - d.min)], want, 1e-12 + 1e-9 * want)
        << what << " at " << k << " samples";
  }
}

auto uniform_cdf(double a, double b) {
  return [=](double x) { return x <= a ? 0.0 : x >= b ? 1.0 : (x - a) / (b - a); };
}
auto normal_cdf(double mean, double sd) {
  return [=](double x) { return 0.5 * std::erfc(-(x - mean) / (sd * std::sqrt(2.0))); };
}

TEST(golden, hand_computed_values_of_the_lowering_fixtures) {
  {
    SCOPED_TRACE("tests/lowering/levels.tables.json");
    const auto t = golden("tests/lowering/levels.tables.json");
    EXPECT_DOUBLE_EQ(t.dt, 0.1);
    // normal(mean: 1 s, sd: 0.2 s) within [0.5 s, 1.5 s]: 5 to 15 samples
    const auto& lift = duration_of(t, "lift");
    EXPECT_EQ(lift.min, 5);
    EXPECT_EQ(lift.max, 15);
    expect_discretised(lift, 0.1, normal_cdf(1.0, 0.2), "lift");
    EXPECT_NEAR(lift.pmf[5], 0.5 * (std::erf(0.25 / std::sqrt(2.0)) * 2) /
                                 (std::erf(2.75 / std::sqrt(2.0))),
                1e-12);  // 10 samples: mass on (0.95, 1.05] over the mass on (0.45, 1.55]
    // exactly(0.4 s): a point mass on 4 samples; within [3 samples, 6 samples]: uniform, 1/4 each
    const auto& hold = duration_of(t, "hold");
    EXPECT_EQ(hold.min, 4);
    EXPECT_EQ(hold.max, 4);
    EXPECT_EQ(hold.pmf, std::vector<double>{1.0});
    const auto& park = duration_of(t, "park");
    EXPECT_EQ(park.min, 3);
    EXPECT_EQ(park.max, 6);
    for (double p : park.pmf) EXPECT_NEAR(p, 0.25, 1e-15);
    // transition rows as written
    EXPECT_DOUBLE_EQ(initial(t, "arm", "lift"), 1.0);
    EXPECT_DOUBLE_EQ(transition(t, "arm", "lift", "hold"), 0.6);
    EXPECT_DOUBLE_EQ(transition(t, "arm", "lift", "lower"), 0.4);
    EXPECT_DOUBLE_EQ(transition(t, "arm", "lift", "lift"), 0.0);
    EXPECT_DOUBLE_EQ(transition(t, "arm", "lift", "end"), 0.0);
    EXPECT_DOUBLE_EQ(transition(t, "arm", "lower", "end"), 0.1);
    EXPECT_NEAR(transition(t, "base", "park", "drive"), 2.0 / 3, 1e-15);
    EXPECT_NEAR(transition(t, "base", "park", "park"), 1.0 / 3, 1e-15);
    EXPECT_NEAR(initial(t, "base", "drive"), 0.5, 1e-15);
    // masks: same stream before | meets, symmetrised (bits 0, 1, 7, 8); a rule on (hold, hold)
    // holds in both orders (before | after); other streams without a hard rule: all 13
    const auto L = [&](const char* n) { return static_cast<std::size_t>(*t.find_label(n)); };
    EXPECT_EQ(t.admissible_mask(L("lift"), L("hold")), 1 + 2 + 128 + 256);
    EXPECT_EQ(t.admissible_mask(L("hold"), L("hold")), 1 + 128);
    EXPECT_EQ(t.admissible_mask(L("lift"), L("drive")), 8191);
    ASSERT_EQ(t.admissible.soft.size(), 1u);
    EXPECT_EQ(t.admissible.soft[0].a, static_cast<int>(L("lift")));
    EXPECT_EQ(t.admissible.soft[0].b, static_cast<int>(L("park")));
    EXPECT_EQ(t.admissible.soft[0].relations, 1 + 128);  // before | after
    EXPECT_DOUBLE_EQ(t.admissible.soft[0].confidence, 0.8);
  }
  {
    SCOPED_TRACE("tests/lowering/handover.tables.json");
    const auto t = golden("tests/lowering/handover.tables.json");
    EXPECT_DOUBLE_EQ(t.dt, 0.02);
    const auto& grasp = duration_of(t, "grasp");  // normal(400 ms, 80 ms) within [100 ms, 1 s]
    EXPECT_EQ(grasp.min, 5);
    EXPECT_EQ(grasp.max, 50);
    expect_discretised(grasp, 0.02, normal_cdf(0.4, 0.08), "grasp");
    // uniform(0.5 s, 4 s): quantiles 0.5035 s and 3.9965 s, 25 to 200 samples; each inner sample
    // has mass 0.02 / 3.5 = 1/175, the two end samples half of it
    const auto& hold = duration_of(t, "hold");
    EXPECT_EQ(hold.min, 25);
    EXPECT_EQ(hold.max, 200);
    EXPECT_NEAR(hold.pmf.front(), 1.0 / 350, 1e-14);
    EXPECT_NEAR(hold.pmf[1], 1.0 / 175, 1e-14);
    EXPECT_NEAR(hold.pmf.back(), 1.0 / 350, 1e-14);
    EXPECT_DOUBLE_EQ(transition(t, "right_hand", "reach", "grasp"), 0.9);
    EXPECT_DOUBLE_EQ(transition(t, "right_hand", "reach", "reach"), 0.1);
    EXPECT_DOUBLE_EQ(transition(t, "right_hand", "release", "end"), 0.3);
    EXPECT_DOUBLE_EQ(transition(t, "left_hand", "hold", "hold"), 1.0);
    // the composite `give`: r before | meets g (bits 0, 1) and g meets p
    ASSERT_EQ(t.composites.size(), 1u);
    const auto& give = t.composites[0];
    ASSERT_EQ(give.slot_count(), 4u);
    EXPECT_EQ(give.relation(0, 1), 1 + 2);
    EXPECT_EQ(give.relation(1, 0), 128 + 256);
    EXPECT_EQ(give.relation(1, 2), 2);
    EXPECT_EQ(give.relation(0, 0), 64);
    EXPECT_EQ(give.duration_max, 300);  // within [1 s, 6 s] at 50 Hz
  }
}

TEST(golden, hand_computed_values_of_the_bundled_tasks) {
  {
    SCOPED_TRACE("tests/lowering/tasks/reaching.tables.json");
    const auto t = golden("tests/lowering/tasks/reaching.tables.json");
    EXPECT_DOUBLE_EQ(t.dt, 1.0 / 250);
    const auto& d = duration_of(t, "I_to_A");
    EXPECT_EQ(d.min, 251);
    EXPECT_EQ(d.max, 251);
    EXPECT_EQ(d.pmf, std::vector<double>{1.0});
    EXPECT_NEAR(initial(t, "right_arm", "I_to_B"), 1.0 / 3, 1e-15);
    EXPECT_DOUBLE_EQ(transition(t, "right_arm", "I_to_A", "A_to_B"), 0.5);
    EXPECT_DOUBLE_EQ(transition(t, "right_arm", "I_to_A", "A_to_C"), 0.5);
    EXPECT_DOUBLE_EQ(transition(t, "right_arm", "I_to_A", "B_to_A"), 0.0);
  }
  {
    SCOPED_TRACE("tests/lowering/tasks/handover.tables.json");
    const auto t = golden("tests/lowering/tasks/handover.tables.json");
    // uniform(0.4 s, 1.5 s) at 50 Hz, over the support the table gives
    expect_discretised(duration_of(t, "retract"), 0.02, uniform_cdf(0.4, 1.5), "retract");
    EXPECT_DOUBLE_EQ(transition(t, "right_hand", "approach", "preshape"), 1.0);
  }
  {
    SCOPED_TRACE("tests/lowering/tasks/coffee.tables.json");
    const auto t = golden("tests/lowering/tasks/coffee.tables.json");
    const auto& grasp = duration_of(t, "grasp_cup");  // normal(0.4 s, 0.1 s) within [0.1 s, 1 s]
    EXPECT_EQ(grasp.min, 10);
    EXPECT_EQ(grasp.max, 100);
    expect_discretised(grasp, 0.01, normal_cdf(0.4, 0.1), "grasp_cup");
    expect_discretised(duration_of(t, "hold_cup"), 0.01, uniform_cdf(2, 8), "hold_cup");
    EXPECT_DOUBLE_EQ(initial(t, "left_hand", "reach_cup"), 0.8);
    EXPECT_DOUBLE_EQ(initial(t, "left_hand", "rest_left"), 0.2);
    EXPECT_DOUBLE_EQ(transition(t, "left_hand", "rest_left", "reach_cup"), 1.0);
  }
  {
    SCOPED_TRACE("tests/lowering/tasks/assembly.tables.json");
    const auto t = golden("tests/lowering/tasks/assembly.tables.json");
    const auto& screw = duration_of(t, "screw");  // normal(3 s, 0.8 s) within [1 s, 6 s]
    EXPECT_EQ(screw.min, 100);
    EXPECT_EQ(screw.max, 600);
    expect_discretised(screw, 0.01, normal_cdf(3, 0.8), "screw");
    expect_discretised(duration_of(t, "hold_housing"), 0.01, uniform_cdf(3, 20), "hold_housing");
    EXPECT_DOUBLE_EQ(initial(t, "left_hand", "hold_housing"), 0.7);
    EXPECT_DOUBLE_EQ(transition(t, "left_hand", "idle_left", "hold_housing"), 1.0);
  }
}

}  // namespace
}  // namespace maherp::tables_test
