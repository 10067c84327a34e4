// Internal pieces of the reaching evaluation shared by its parts (models, data, report).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maherp/eval/reaching.hpp"
#include "maherp/runtime/dataset.hpp"
#include "maherp/runtime/predictors.hpp"
#include "maherp/runtime/statistics.hpp"

namespace maherp::eval::detail {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

// The file of a model in the models directory: <stem>-<data set>.safetensors.
fs::path model_path(const fs::path& dir, const std::string& stem, const std::string& set);
// The data set whose models evaluate `set` (reaching_eval_options::model_set).
const std::string& models_of(const reaching_eval_options& o, const std::string& set);

// The forecasters' file stems and the report names of their rows.
struct forecaster_kind {
  std::string stem;    // forecaster, ridge, constant-velocity
  std::string report;  // transformer, dct_ridge, constant_velocity
};
const std::vector<forecaster_kind>& forecaster_kinds();
// The file stem of a dynamics model's forecaster (forecaster for the Transformer); empty for none.
std::string dynamics_stem(dynamics_model d);
// The forecasters the options need: the chosen forecast rows, and for the end-to-end run the
// Transformer and the dynamics model.
std::vector<forecaster_kind> needed_forecasters(const reaching_eval_options& o);

// Every model of one data set, loaded and checked.
struct model_set {
  std::string dataset;
  std::map<std::string, std::unique_ptr<runtime::forecaster>> forecasters;  // by stem
  std::vector<std::unique_ptr<runtime::classifier>> classifiers;  // classifier_groups() order
  // classes[g][i]: class index of group g's i-th data label
  std::vector<std::vector<int>> classes;
};
// Loads the models of `set` the options need; an error names the file.
std::optional<std::string> load_models(const reaching_eval_options& o, const std::string& set,
                                       bool forecasters, bool classifiers, model_set& out);

// The data sets to evaluate: o.datasets or those of D-0, D-0-10-30 the manifest has.
std::vector<std::string> datasets_of(const reaching_eval_options& o,
                                     const runtime::dataset_manifest& m);

// A thread CPU-time stopwatch (seconds), or a stopped clock when timing is off.
double cpu_seconds(bool timing);

// The mean and population sd of v as the report prints them: {0, 0} for no values.
inline runtime::mean_sd mean_and_sd_or_zero(std::span<const double> v) {
  return runtime::mean_and_population_sd(v).value_or(runtime::mean_sd{});
}

// Forecasting on one data set: json under forecast.<set>; figures into o.output.
json forecast_dataset(const reaching_eval_options& o, const runtime::dataset& data,
                      const runtime::dataset& clean, model_set& models, const std::string& prefix);
// Classification on one data set: json under classify.<set>.
json classify_dataset(const reaching_eval_options& o, const runtime::dataset& data,
                      model_set& models, const std::string& prefix);
// The end-to-end chain: json under end_to_end; figures into o.output.
json end_to_end(const reaching_eval_options& o, std::map<std::string, model_set>& models);

// report.md from report.json.
std::string markdown_report(const json& report, const reaching_eval_options& o);

// Writes bytes into o.output/name (atomically); throws std::runtime_error on failure.
void write_output(const reaching_eval_options& o, const std::string& name, const std::string& bytes);

// The report's progress hook.
void progress(const reaching_eval_options& o, const std::string& what, std::size_t done,
              std::size_t total);

// Plots of joint trajectories (black) and forecasts (red) in two configuration-space planes,
// written as <name>-q1q2.png and <name>-q1q3.png. truth: n x 3; forecasts: each start s and P x 3.
void configuration_plot(const reaching_eval_options& o, const std::string& name,
                        const std::string& title, const std::vector<double>& truth,
                        const std::vector<std::pair<std::size_t, std::vector<double>>>& forecasts);

}  // namespace maherp::eval::detail
