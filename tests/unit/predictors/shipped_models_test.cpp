// The shipped reaching models (models/reaching/*.safetensors) load and reach the required accuracy
// on the shipped test sample (models/reaching/test-sample/, test-split trajectories only).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "maherp/runtime/dataset.hpp"
#include "maherp/runtime/predictor_binding.hpp"
#include "maherp/runtime/predictor_scoring.hpp"
#include "maherp/runtime/predictors.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace {

namespace fs = std::filesystem;
using namespace maherp::runtime;

// ---- The accuracy the shipped models must reach (adjust here, nowhere else) ------------------
// The Transformer forecaster trained on D-0, on the D-0 sample: per label and joint.
constexpr double forecaster_rmse_max = 0.01;  // rad
constexpr double forecaster_pcc_min = 0.95;
// Every other forecaster (baselines, the D-0-10-30 forecaster) on the D-0 sample: a sanity bound.
constexpr double other_forecaster_rmse_max = 0.1;  // rad
// Classifiers: the share of test trajectories whose majority vote over the 10-sample sliding
// windows is the true class, on the sample of their own data set.
constexpr double classifier_accuracy_min_d0 = 0.95;
constexpr double classifier_accuracy_min_d0_10_30 = 0.90;
// Forecasts start every this many samples (as in `maherp train`'s report).
constexpr int forecast_stride = 10;

const fs::path models_dir = fs::path(MAHERP_SOURCE_DIR) / "models" / "reaching";
const fs::path sample_dir = models_dir / "test-sample";

const std::vector<std::string> movement_labels{"I_to_A", "I_to_B", "I_to_C", "A_to_B", "A_to_C",
                                               "B_to_A", "B_to_C", "C_to_A", "C_to_B"};
struct classifier_case {
  std::string name;
  std::vector<std::string> classes;  // the level-0 labels it separates
};
const std::vector<classifier_case> classifier_cases{{"I_to_ABC", {"I_to_A", "I_to_B", "I_to_C"}},
                                                    {"A_to_BC", {"A_to_B", "A_to_C"}},
                                                    {"B_to_AC", {"B_to_A", "B_to_C"}},
                                                    {"C_to_AB", {"C_to_A", "C_to_B"}}};

std::vector<std::string> forecaster_names() {
  return {"forecaster-D-0", "ridge-D-0", "constant-velocity-D-0", "forecaster-D-0-10-30", "ridge-D-0-10-30",
          "constant-velocity-D-0-10-30"};
}

std::vector<std::string> all_names() {
  auto names = forecaster_names();
  for (const char* ds : {"D-0", "D-0-10-30"})
    for (const auto& c : classifier_cases) names.push_back("classifier-" + c.name + "-" + ds);
  return names;
}

fs::path model_path(const std::string& name) { return models_dir / (name + ".safetensors"); }

// Until the trained models are committed, models/reaching/ holds only the test sample: the tests
// skip, naming what is missing. Once any model file is there, every one must be.
bool models_committed() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(models_dir, ec))
    if (e.path().extension() == ".safetensors") return true;
  return false;
}

std::string missing_files() {
  std::string r;
  for (const auto& n : all_names())
    if (!fs::exists(model_path(n))) r += (r.empty() ? "" : ", ") + model_path(n).string();
  return r;
}

#define SKIP_UNTIL_COMMITTED()                                                                 \
  if (!models_committed())                                                                     \
  GTEST_SKIP() << "no shipped model in " << models_dir.string() << " yet; missing: " << missing_files()

const dataset& sample(const std::string& name) {
  static std::map<std::string, dataset> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    auto d = load_dataset(sample_dir, name);
    if (!d) throw std::runtime_error(d.error());
    it = cache.emplace(name, std::move(*d.value)).first;
  }
  return it->second;
}

std::vector<double> trajectory(const dataset_label& l, std::size_t k, std::size_t T) {
  return std::vector<double>(l.q.begin() + std::ptrdiff_t(k * T * 3), l.q.begin() + std::ptrdiff_t((k + 1) * T * 3));
}

TEST(shipped_models, test_sample_is_valid) {
  // Sizes and checksums of every array, and the views the models are checked on.
  auto e = verify_dataset(sample_dir);
  EXPECT_FALSE(e) << *e;
  for (const char* ds : {"D-0", "D-0-10-30"}) {
    const dataset& d = sample(ds);
    ASSERT_EQ(d.labels.size(), movement_labels.size());
    for (const auto& l : d.labels)
      for (std::size_t k = 0; k < l.count; ++k) EXPECT_TRUE(l.test[k]) << l.name << " " << k;
  }
}

TEST(shipped_models, every_file_is_present) {
  SKIP_UNTIL_COMMITTED();
  for (const auto& n : all_names()) EXPECT_TRUE(fs::exists(model_path(n))) << model_path(n).string() << " is missing";
}

TEST(shipped_models, forecasters_reach_their_accuracy) {
  SKIP_UNTIL_COMMITTED();
  const dataset& d = sample("D-0");
  const std::size_t T = d.samples;
  for (const auto& name : forecaster_names()) {
    SCOPED_TRACE(name);
    if (!fs::exists(model_path(name))) {
      ADD_FAILURE() << model_path(name).string() << " is missing";
      continue;
    }
    auto f = load_forecaster(model_path(name));
    ASSERT_TRUE(f) << f.error();
    forecaster& model = **f.value;
    EXPECT_EQ(model.info().window, 100);
    EXPECT_EQ(model.info().horizon, 50);
    EXPECT_EQ(model.info().channels, (std::vector<std::string>{"q1", "q2", "q3"}));
    const bool strict = name == "forecaster-D-0";
    for (const auto& label : movement_labels) {
      const int li = model.info().label_index(label);
      ASSERT_GE(li, 0) << name << " has no label " << label;
      const dataset_label* l = d.find(label);
      ASSERT_NE(l, nullptr);
      // RMSE over every forecast sample of the label's trajectories; PCC the mean over forecasts.
      std::vector<double> se(3, 0.0), pcc(3, 0.0);
      std::vector<std::size_t> n_se(3, 0), n_pcc(3, 0);
      for (std::size_t k = 0; k < l->count; ++k) {
        trajectory_forecasts r;
        auto e = forecast_along(model, trajectory(*l, k, T), li, forecast_stride, 0, r);
        ASSERT_FALSE(e) << *e;
        for (std::size_t j = 0; j < 3; ++j) {
          const double n = double(r.starts.size()) * r.steps;
          se[j] += r.rmse[j] * r.rmse[j] * n, n_se[j] += std::size_t(n);
          pcc[j] += r.pcc[j] * double(r.pcc_count[j]), n_pcc[j] += r.pcc_count[j];
        }
      }
      for (std::size_t j = 0; j < 3; ++j) {
        const double rmse = std::sqrt(se[j] / double(n_se[j])), mean_pcc = n_pcc[j] ? pcc[j] / double(n_pcc[j]) : 0.0;
        std::cout << fmt::format("{:<28} {:<7} q{}  RMSE {:.3e} rad  PCC {:.5f}\n", name, label, j + 1, rmse, mean_pcc);
        EXPECT_TRUE(std::isfinite(rmse)) << label << " q" << j + 1;
        if (strict) {
          EXPECT_LE(rmse, forecaster_rmse_max) << label << " q" << j + 1 << ": measured RMSE " << rmse << " rad";
          EXPECT_GE(mean_pcc, forecaster_pcc_min) << label << " q" << j + 1 << ": measured PCC " << mean_pcc;
        } else {
          EXPECT_LE(rmse, other_forecaster_rmse_max) << label << " q" << j + 1 << ": measured RMSE " << rmse << " rad";
        }
      }
    }
  }
}

TEST(shipped_models, classifiers_reach_their_accuracy) {
  SKIP_UNTIL_COMMITTED();
  for (const auto& [ds, threshold] : {std::pair{"D-0", classifier_accuracy_min_d0},
                                      std::pair{"D-0-10-30", classifier_accuracy_min_d0_10_30}}) {
    const dataset& d = sample(ds);
    for (const auto& c : classifier_cases) {
      const std::string name = "classifier-" + c.name + "-" + ds;
      SCOPED_TRACE(name);
      if (!fs::exists(model_path(name))) {
        ADD_FAILURE() << model_path(name).string() << " is missing";
        continue;
      }
      auto m = load_classifier(model_path(name));
      ASSERT_TRUE(m) << m.error();
      classifier& model = **m.value;
      EXPECT_EQ(model.info().labels, c.classes) << "the classes are the level-0 labels";
      EXPECT_EQ(model.info().window, 10);
      std::size_t total = 0, vote_ok = 0, prefix_ok = 0;
      for (std::size_t ci = 0; ci < c.classes.size(); ++ci) {
        const dataset_label* l = d.find(c.classes[ci]);
        ASSERT_NE(l, nullptr);
        for (std::size_t k = 0; k < l->count; ++k) {
          trajectory_classes r;
          auto e = classify_along(model, trajectory(*l, k, d.samples), 0, r);
          ASSERT_FALSE(e) << *e;
          ++total;
          vote_ok += r.vote == int(ci);
          prefix_ok += r.prefix == int(ci);
        }
      }
      const double accuracy = double(vote_ok) / double(total);
      std::cout << fmt::format("{:<28} {} trajectories: majority vote {:.3f}, whole prefix {:.3f}\n", name, total,
                               accuracy, double(prefix_ok) / double(total));
      EXPECT_GE(accuracy, threshold) << name << ": measured accuracy " << accuracy << " (" << vote_ok << " of " << total
                                     << " trajectories)";
    }
  }
}

TEST(shipped_models, reaching_task_binds_them) {
  SKIP_UNTIL_COMMITTED();
  // The tables of tasks/reaching.task (the golden test keeps this file equal to what the compiler
  // writes); their predictor paths are relative to the source root.
  auto t = load_tables_file(fs::path(MAHERP_SOURCE_DIR) / "tests/lowering/tasks/reaching.tables.json");
  ASSERT_TRUE(t.value) << t.problems.front().message();
  for (auto& p : t.value->predictors) p.path = (fs::path(MAHERP_SOURCE_DIR) / p.path).string();
  auto b = load_bound_predictors(*t.value);
  ASSERT_TRUE(b) << b.error();
  ASSERT_EQ(b.value->forecasters.size(), 1u);
  ASSERT_EQ(b.value->classifiers.size(), classifier_cases.size());
  EXPECT_EQ(b.value->forecasters[0].bindings.size(), movement_labels.size());
  for (const auto& f : b.value->forecasters)
    for (const auto& x : f.bindings)
      EXPECT_EQ(t.value->labels[std::size_t(x.table_label)].name, f.model->info().labels[std::size_t(x.model_label)]);
  for (std::size_t i = 0; i < classifier_cases.size(); ++i) {
    const auto& c = b.value->classifiers[i];
    ASSERT_EQ(c.bindings.size(), classifier_cases[i].classes.size()) << c.path;
    for (const auto& x : c.bindings)
      EXPECT_EQ(t.value->labels[std::size_t(x.table_label)].name, c.model->info().labels[std::size_t(x.model_label)]);
  }
}

}  // namespace
