// The reaching evaluation: its small metrics against hand-computed values, the input checks, and
// a tiny full run (synthetic data set, seeded random models) for the report's structure, finite
// numbers and byte-identical reruns.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "../predictors/helpers.hpp"
#include "maherp/eval/reaching.hpp"
#include "maherp/runtime/dataset.hpp"
#include "maherp/runtime/hash.hpp"
#include "maherp/runtime/intervals.hpp"
#include "maherp/sim/dataset_writer.hpp"
#include "maherp/sim/generator.hpp"
#include "../test_files.hpp"

namespace {

namespace fs = std::filesystem;
namespace ev = maherp::eval;
namespace rt = maherp::runtime;
namespace sim = maherp::sim;

// The end-to-end filter's documented defaults: the paper's loop at every sample, ridge dynamics
// evidence (docs/evaluation.md).
TEST(reaching_options, end_to_end_defaults_are_the_documented_ones) {
  const ev::reaching_eval_options o;
  EXPECT_EQ(o.dynamics, ev::dynamics_model::ridge);
  EXPECT_EQ(o.loop_stride, 1);
  EXPECT_EQ(o.reaches, 1000);
}

// --dynamics: every documented name round-trips, in the order the message lists them.
TEST(reaching_options, every_dynamics_model_name_round_trips) {
  const std::vector<std::string_view> names{"transformer", "ridge", "constant-velocity", "none"};
  ASSERT_EQ(ev::dynamics_model_names.size(), names.size());
  for (auto n : names) {
    auto d = ev::parse_dynamics_model(n);
    ASSERT_TRUE(d) << n;
    EXPECT_EQ(ev::dynamics_model_name(*d), n);
  }
  EXPECT_EQ(ev::dynamics_model_choices, "transformer, ridge, constant-velocity or none");
  for (std::string_view bad : {"", "dct_ridge", "constant_velocity", "Ridge", "forecaster"})
    EXPECT_FALSE(ev::parse_dynamics_model(bad)) << bad;
}

TEST(reaching_metrics, vote_and_decision) {
  // Votes 0,1,1,2,0: a tie of 0 and 1 goes to the larger probability sum.
  std::vector<int> votes{0, 1, 1, 2, 0};
  EXPECT_EQ(ev::majority_vote(votes, std::vector<double>{1.0, 2.0, 0.5}, 3), 1);
  EXPECT_EQ(ev::majority_vote(votes, std::vector<double>{2.0, 1.0, 0.5}, 3), 0);
  EXPECT_EQ(ev::majority_vote(std::vector<int>{2, 2, 1}, std::vector<double>{0, 9, 0}, 3), 2);
  EXPECT_EQ(ev::majority_vote(std::vector<int>{}, std::vector<double>{}, 3), -1);
  std::vector<double> belief{0.2, 0.95, 0.5, 0.91, 0.99, 0.93};
  ASSERT_TRUE(ev::time_to_decision(belief));
  EXPECT_EQ(*ev::time_to_decision(belief), 3u);
  EXPECT_FALSE(ev::time_to_decision(std::vector<double>{0.95, 0.5}));
}

TEST(uniform_targets, inside_their_cells_and_off_the_grid) {
  sim::target_volume v{"B", sim::vec3(0.4, -0.1, 0.2), 0.05, 10};
  auto grid = sim::trajectory_targets(v, 1000);
  auto a = sim::uniform_targets(v, 1000, 7), b = sim::uniform_targets(v, 1000, 7);
  auto c = sim::uniform_targets(v, 1000, 8);
  ASSERT_EQ(a.size(), 1000u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double off = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(std::abs(a[k][j] - grid[k][j]), 0.0025 + 1e-12);  // inside the 5 mm cell
      off = std::max(off, std::abs(a[k][j] - grid[k][j]));
    }
  EXPECT_GT(off, 0.002);  // not on the grid
}

// ---- A tiny full run ---------------------------------------------------------------------------

fs::path scratch(const std::string& name) { return maherp::test::scratch("eval", name); }

using maherp::test::slurp;

// Nine labels x `per_label` synthetic smooth reaches (no solver): a data set written by the
// simulator's writer.
fs::path synthetic_data(const std::string& name, int per_label, double test_fraction,
                        std::vector<int> noise = {0}) {
  sim::arm_model arm;
  sim::generation_options gen;
  gen.per_label = per_label;
  sim::generation_result result;
  int li = 0;
  for (const auto& label : gen.labels) {
    sim::label_result lr{label, {}};
    for (int k = 0; k < per_label; ++k) {
      sim::reach_record r;
      r.index = k;
      r.ok = true;
      r.attempts = 1;
      r.status = "synthetic";
      for (int t = 0; t < 251; ++t) {
        sim::state x = sim::state::Zero();
        const double s = t / 250.0, bell = s * s * (3 - 2 * s);
        for (int j = 0; j < 3; ++j)
          x[j] = 0.2 * j + 0.5 * bell * std::cos(0.7 * li + j) + 0.01 * k * s;
        for (int m = 6; m < sim::n_state; ++m) x[m] = 0.1;
        r.x.push_back(x);
      }
      r.u.assign(250, sim::control::Zero());
      lr.reaches.push_back(r);
    }
    result.labels.push_back(lr);
    ++li;
  }
  sim::write_options wo;
  wo.noise = noise;
  wo.test_fraction = test_fraction;
  const fs::path dir = scratch(name);
  if (auto e = sim::write_dataset(dir, arm, gen, result, wo)) throw std::runtime_error(*e);
  return dir;
}

std::string training_checksum(const rt::dataset_manifest& man, const std::vector<std::string>& labels) {
  std::uint64_t h = rt::fnv1a64("D-0");
  for (const auto& l : labels) h = rt::fnv1a64(man.find(l, "q", 0)->checksum, h);
  return rt::checksum_string(h);
}

void write_model(const fs::path& file, rt::model_file m, std::uint64_t seed,
                 const std::string& checksum) {
  maherp::test::fill_random(m, seed, 0.2f);
  m.metadata["training_data"] = checksum;
  m.metadata["dataset"] = "D-0";
  if (auto e = rt::write_model_file(file, m)) throw std::runtime_error(*e);
}

// Seeded random models with the evaluation's names, each recording the data's checksum.
fs::path tiny_models(const fs::path& data, const std::string& name) {
  const fs::path dir = scratch(name);
  fs::create_directories(dir);
  auto man = *rt::read_dataset_manifest(data).value;
  const auto& labels = sim::standard_labels();
  const std::string all = training_checksum(man, labels);
  auto forecaster = maherp::test::transformer_meta(rt::transformer_forecaster_name, 9, 8, 2, 1, 8, 100, 50);
  forecaster.metadata["labels"] = rt::json_string_list(labels);
  write_model(dir / "forecaster-D-0.safetensors", forecaster, 1, all);
  rt::model_file ridge;
  ridge.metadata = {{"architecture", std::string(rt::dct_ridge_name)}, {"labels", rt::json_string_list(labels)},
                    {"channels", rt::json_string_list({"q1", "q2", "q3"})}, {"window", "100"},
                    {"horizon", "50"}, {"basis", "4"}};
  write_model(dir / "ridge-D-0.safetensors", ridge, 2, all);
  rt::model_file cv = ridge;
  cv.metadata["architecture"] = std::string(rt::constant_velocity_name);
  cv.metadata.erase("basis");
  write_model(dir / "constant-velocity-D-0.safetensors", cv, 3, all);
  std::uint64_t seed = 4;
  for (const auto& g : ev::classifier_groups()) {
    auto c = maherp::test::transformer_meta(rt::transformer_classifier_name, int(g.labels.size()), 8, 2, 1, 8, 10, 251);
    c.metadata["labels"] = rt::json_string_list(g.labels);
    c.metadata["data_labels"] = rt::json_string_list(g.labels);
    write_model(dir / ("classifier-" + g.name + "-D-0.safetensors"), c, seed++, training_checksum(man, g.labels));
  }
  return dir;
}

// The reaching task's tables, built by hand as the compiler lowers tasks/reaching.task: one
// stream, nine movements of exactly 251 samples, the next target uniform over the two others.
rt::tables reaching_tables() {
  rt::tables t;
  t.task = "reaching";
  t.dt = 0.004;
  rt::level_table l0;
  l0.name = "movement";
  rt::stream_table st;
  st.name = "right_arm";
  const auto& labels = sim::standard_labels();
  for (const auto& name : labels) {
    rt::label_table lt;
    lt.name = name;
    lt.stream = 0;
    lt.duration.min = lt.duration.max = 251;
    lt.duration.pmf = {1.0};
    rt::derive_duration(lt.duration);
    st.labels.push_back(int(t.labels.size()));
    l0.labels.push_back(int(t.labels.size()));
    t.labels.push_back(lt);
  }
  st.initial = {1.0 / 3, 1.0 / 3, 1.0 / 3, 0, 0, 0, 0, 0, 0};
  for (const auto& from : labels) {
    for (const auto& to : labels) st.transitions.push_back(to[0] == from[5] ? 0.5 : 0.0);
    st.transitions.push_back(0.0);
  }
  t.streams.push_back(st);
  t.levels.push_back(l0);
  t.admissible.masks.assign(81, maherp::runtime::all_relations);
  return t;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

void expect_finite(const nlohmann::json& j, const std::string& where) {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) expect_finite(v, where + "/" + k);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) expect_finite(j[i], where + "/" + std::to_string(i));
  }
}

struct tiny_run : ::testing::Test {
  static inline fs::path data, models;
  static inline rt::tables tables;
  static void SetUpTestSuite() {
    data = synthetic_data("data", 10, 0.1);
    models = tiny_models(data, "models");
    tables = reaching_tables();
  }
  ev::reaching_eval_options options(const std::string& out) {
    ev::reaching_eval_options o;
    o.data = data;
    o.models = models;
    o.output = scratch(out);
    o.stride = 20;
    o.class_stride = 20;
    o.prefix_step = 50;
    o.reaches = 2;
    o.table_reaches = 2;
    o.noise = {0, 30};
    o.loop_stride = 50;
    o.dynamics = ev::dynamics_model::ridge;
    o.timing = false;
    o.reaching_tables = &tables;
    return o;
  }
};

TEST_F(tiny_run, bad_input_is_refused_before_any_work) {
  auto o = options("bad");
  EXPECT_FALSE(ev::check_reaching_inputs(o));
  // A missing predictor.
  const fs::path saved = models / "saved.safetensors";
  fs::rename(models / "classifier-B_to_AC-D-0.safetensors", saved);
  auto e = ev::check_reaching_inputs(o);
  fs::rename(saved, models / "classifier-B_to_AC-D-0.safetensors");
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("classifier-B_to_AC-D-0.safetensors: missing"), std::string::npos) << *e;
  // A model trained on other data (another checksum).
  auto other = o;
  other.models = scratch("other-models");
  fs::copy(models, other.models);
  auto m = *rt::read_model_file(other.models / "ridge-D-0.safetensors").value;
  m.metadata["training_data"] = "fnv1a64:0123456789abcdef";
  ASSERT_FALSE(rt::write_model_file(other.models / "ridge-D-0.safetensors", m));
  e = ev::check_reaching_inputs(other);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("ridge-D-0.safetensors: the model was trained on other data"), std::string::npos) << *e;
  // A data set without a test split.
  auto no_test = o;
  no_test.data = synthetic_data("no-test", 2, 0.0);
  e = ev::check_reaching_inputs(no_test);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("no test split"), std::string::npos) << *e;
  EXPECT_FALSE(fs::exists(o.output / "report.json"));
}

TEST_F(tiny_run, report_structure_finite_and_byte_identical) {
  auto o = options("run1");
  ASSERT_FALSE(ev::run_reaching_eval(o));
  const auto r = read_json(o.output / "report.json");
  expect_finite(r, "");
  // The options by name, as --dynamics takes them.
  EXPECT_EQ(r["protocol"]["dynamics"], "ridge");
  for (const auto& label : sim::standard_labels())
    for (const char* model : {"transformer", "dct_ridge", "constant_velocity"}) {
      const auto& row = r["forecast"]["D-0"][label][model];
      for (const char* k : {"rmse_mean", "rmse_std", "pcc_mean", "pcc_std"}) {
        ASSERT_TRUE(row.contains(k)) << label << " " << model << " " << k;
        EXPECT_EQ(row[k].size(), 3u);
      }
      EXPECT_TRUE(row.contains("time_mean_s"));
      EXPECT_TRUE(row.contains("time_std_s"));
      // 1 test trajectory, window starts 0, 20, ..., 100 (W + P = 150 of 251 samples): 6.
      EXPECT_EQ(row["windows"].get<int>(), 6);
    }
  for (const auto& g : ev::classifier_groups())
    for (const char* p : {"sliding_window", "prefix", "filter"}) {
      const auto& e = r["classify"]["D-0"][g.name][p];
      ASSERT_TRUE(e.contains("accuracy")) << g.name << p;
      EXPECT_GE(e["accuracy"].get<double>(), 0.0);
      EXPECT_LE(e["accuracy"].get<double>(), 1.0);
      EXPECT_TRUE(e.contains("macro_f1"));
      EXPECT_EQ(e["classes"].size(), g.labels.size());
      EXPECT_EQ(e["confusion"].size(), g.labels.size());
      std::size_t total = 0;
      for (const auto& row : e["confusion"])
        for (const auto& c : row) total += c.get<std::size_t>();
      EXPECT_EQ(total, g.labels.size());  // one test trajectory per label
    }
  const auto& prefix = r["classify"]["D-0"]["I_to_ABC"]["prefix"];
  EXPECT_EQ(prefix["prefix_samples"], nlohmann::json({50, 100, 150, 200, 250, 251}));
  EXPECT_EQ(prefix["prefix_accuracy"].size(), 6u);
  for (const char* noise : {"0", "30"})
    for (const char* p : {"majority_vote", "filter"}) {
      const auto& s = r["end_to_end"][noise][p];
      EXPECT_EQ(s["movements"].get<int>(), 2);
      EXPECT_LE(s["correct"].get<int>(), 2);
      EXPECT_EQ(s["ci95"].size(), 2u);
    }
  EXPECT_EQ(r["end_to_end"]["table"]["rows"].size(), 2u);
  for (const char* f : {"report.md", "confusion-D-0-I_to_ABC-filter.png", "prefix-accuracy-D-0.png",
                        "end-to-end-timeline-noise0.png", "end-to-end-reach-1-q1q2.png",
                        "forecast-D-0-I_to_A-q1q3.png"})
    EXPECT_TRUE(fs::exists(o.output / f)) << f;
  // The table run's timeline: the truth's movements and composites; the vote's movement and
  // composite per true movement; the filter's on-line movement runs tiling the whole chain.
  {
    auto read = rt::read_intervals_file(o.output / "end-to-end-2-noise0.intervals.json");
    ASSERT_TRUE(read.value) << (read.problems.empty()
                                    ? ""
                                    : read.problems[0].location + ": " + read.problems[0].reason);
    const auto& f = *read.value;
    ASSERT_EQ(f.tracks.size(), 3u);
    auto level = [](const rt::track& t, int l) {
      std::vector<rt::interval> out;
      for (const auto& i : t.intervals)
        if (i.level == l) out.push_back(i);
      return out;
    };
    const auto truth0 = level(f.tracks[0], 0), vote0 = level(f.tracks[2], 0);
    ASSERT_EQ(truth0.size(), 2u);
    ASSERT_EQ(vote0.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(vote0[k].start, truth0[k].start);
      EXPECT_EQ(vote0[k].end, truth0[k].end);
      EXPECT_EQ(vote0[k].stream, truth0[k].stream);
      EXPECT_EQ(vote0[k].label.substr(0, 2), truth0[k].label.substr(0, 2));  // its start volume's classes
    }
    const auto filter0 = level(f.tracks[1], 0);
    ASSERT_FALSE(filter0.empty());
    EXPECT_EQ(filter0.front().start, 0);
    EXPECT_EQ(filter0.back().end, truth0.back().end);
    for (std::size_t k = 1; k < filter0.size(); ++k) {
      EXPECT_EQ(filter0[k].start, filter0[k - 1].end);
      EXPECT_NE(filter0[k].label, filter0[k - 1].label);  // a run ends where the label changes
    }
    for (const auto& i : filter0) {
      EXPECT_GT(i.confidence, 0.0);
      EXPECT_LE(i.confidence, 1.0);
    }
  }
  // The same seed: the same bytes.
  auto again = options("run2");
  ASSERT_FALSE(ev::run_reaching_eval(again));
  for (const auto& entry : fs::directory_iterator(o.output))
    EXPECT_EQ(slurp(entry.path()), slurp(again.output / entry.path().filename()))
        << entry.path().filename();
}

// --model-set: the D-0 models evaluate data set D-50 of data that also holds D-0, their training
// data checked against that D-0; a model set the data lacks is refused unless --other-data.
TEST_F(tiny_run, models_of_another_data_set) {
  const fs::path noisy = synthetic_data("noisy", 10, 0.1, {0, 50});
  auto o = options("model-set");
  o.data = noisy;
  o.datasets = {"D-50"};
  o.model_set = "D-0";
  o.forecast = false;
  o.end_to_end = false;
  ASSERT_FALSE(ev::check_reaching_inputs(o));
  ASSERT_FALSE(ev::run_reaching_eval(o));
  const auto r = read_json(o.output / "report.json");
  EXPECT_TRUE(r["classify"].contains("D-50"));
  EXPECT_FALSE(r["classify"].contains("D-0"));
  EXPECT_EQ(r["protocol"]["model_set"], "D-0");
  // Without --model-set the D-50 models are looked for, and there are none.
  auto own = o;
  own.model_set.clear();
  auto e = ev::check_reaching_inputs(own);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("classifier-I_to_ABC-D-50.safetensors: missing"), std::string::npos) << *e;
  // Models of a data set the data does not have: nothing to check them against.
  auto absent = o;
  absent.model_set = "D-10";
  fs::copy_file(models / "classifier-I_to_ABC-D-0.safetensors", models / "classifier-I_to_ABC-D-10.safetensors",
                fs::copy_options::overwrite_existing);
  e = ev::check_reaching_inputs(absent);
  fs::remove(models / "classifier-I_to_ABC-D-10.safetensors");
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("no data set 'D-10'"), std::string::npos) << *e;
  EXPECT_NE(e->find("--other-data"), std::string::npos) << *e;
}

}  // namespace
