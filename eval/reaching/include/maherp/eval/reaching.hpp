// The paper's evaluation on the reaching data: forecasting (PCC, RMSE, time), classification
// (sliding-window vote, incremental prefix, filter fusion), the end-to-end chain of reaches (the
// paper's majority-vote loop against the MA-HERP filter), written as report.md, report.json and
// PNG figures. The protocols are stated in docs/evaluation.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/option_names.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::eval {

// ---- Small metrics -----------------------------------------------------------------------------

// The statistics (Pearson's correlation, RMSE, mean and population standard deviation, Wilson
// interval) are maherp/runtime/statistics.hpp's.

// The majority vote of per-window classes over `classes` classes: the most frequent class; a tie
// goes to the tied class with the largest summed probability (`probability_sums`), then to the
// lowest index. -1 for no votes.
int majority_vote(std::span<const int> votes, std::span<const double> probability_sums,
                  std::size_t classes);

// The first sample s (0-based, within the movement) such that belief[t] > threshold for every
// t >= s; nullopt when the last belief is not above it.
std::optional<std::size_t> time_to_decision(std::span<const double> belief, double threshold = 0.9);

// ---- The evaluation ----------------------------------------------------------------------------

// The four classifiers of the paper, by start volume: name and the level-0 labels they separate.
struct classifier_group {
  std::string name;  // I_to_ABC, A_to_BC, B_to_AC, C_to_AB
  char from = 'I';
  std::vector<std::string> labels;
};
const std::vector<classifier_group>& classifier_groups();

// The forecaster whose one-step forecasts give the end-to-end filter's dynamics evidence
// (--dynamics): the Transformer (forecaster-<set>), the DCT ridge (ridge-<set>), constant
// velocity (constant-velocity-<set>), or no dynamics evidence.
enum class dynamics_model { transformer, ridge, constant_velocity, none };
inline constexpr std::array<std::string_view, 4> dynamics_model_names{"transformer", "ridge",
                                                                      "constant-velocity", "none"};
inline constexpr std::string_view dynamics_model_choices =
    "transformer, ridge, constant-velocity or none";
inline std::optional<dynamics_model> parse_dynamics_model(std::string_view name) {
  return runtime::parse_option_name<dynamics_model>(dynamics_model_names, name);
}
inline std::string_view dynamics_model_name(dynamics_model d) {
  return runtime::option_name(dynamics_model_names, d);
}

struct reaching_eval_options {
  std::filesystem::path data;    // a maherp.dataset directory
  std::filesystem::path models;  // forecaster-<set>.safetensors, ridge-<set>, ...
  std::filesystem::path output;  // report directory (created)
  std::vector<std::string> datasets;  // empty: D-0 and D-0-10-30, those the data has
  bool forecast = true, classify = true, end_to_end = true;
  // Forecasting: history W, horizon P, window starts every `stride` samples.
  int window = 100, horizon = 50, stride = 1;
  // The forecast rows (transformer, dct_ridge, constant_velocity); empty: all three.
  std::vector<std::string> forecasters;
  double pcc_min_sd = 1e-4;  // rad: below it over a window, that joint's PCC is undefined
  // Classification: sliding windows of `class_window` samples every `class_stride`; prefixes
  // every `prefix_step` samples.
  int class_window = 10, class_stride = 1, prefix_step = 10;
  // End-to-end: reaches in the accuracy run, their noise levels, the table's reach count, seed.
  int reaches = 1000;
  std::vector<int> noise = {0, 10, 30};
  int table_reaches = 15;
  std::uint64_t seed = 1;
  // The majority-vote loop forecasts and classifies every `loop_stride` samples after W.
  int loop_stride = 1;
  // The forecaster whose one-step forecasts give the filter's dynamics evidence. Ridge by
  // default: its forecasts of these reaches are the more accurate, and one sample of Transformer
  // dynamics evidence (a 100-token pass per label, nine labels) costs about half of the 4 ms
  // between two samples at 250 Hz (docs/evaluation.md).
  dynamics_model dynamics = dynamics_model::ridge;
  // Bounded influence of the dynamics evidence: per sample, a label scores at least the best
  // label's score minus this many nats (docs/evaluation.md).
  double dynamics_floor = 5.0;
  // Weight of the (bounded) dynamics evidence: successive one-step residuals of a smooth motion
  // are strongly correlated, so each sample counts as this fraction of an independent one.
  double dynamics_weight = 0.05;
  // Tables of the reaching task (tasks/reaching.task compiled), for the end-to-end filter.
  const runtime::tables* reaching_tables = nullptr;
  // A second data set (e.g. `maherp simulate --targets uniform`) evaluated with the same models
  // for the generalisation section; empty for none.
  std::filesystem::path generalisation;
  // false: models trained on other data are accepted (their training_data is not compared), to
  // measure how they carry over to a new data set.
  bool check_training_data = true;
  // The data set whose models evaluate every data set (`<stem>-<model_set>.safetensors`, e.g.
  // the D-0-10-30 models on D-50); empty: each data set's own. The training-data check then
  // compares against this data set of the evaluated data.
  std::string model_set;
  bool timing = true;  // false: no clock is read, times are reported as 0 (byte-identical reports)
  // (what, done, total), called from the calling thread.
  std::function<void(const std::string&, std::size_t, std::size_t)> progress;
};

// Checks everything before any work: the data sets exist and have a test split, every model the
// chosen parts need is in the models directory, loads, is of the right kind and was trained on
// the data set it is evaluated on (its `training_data` checksum), the reaching tables are given
// and know the nine labels. Returns the first problem as one sentence naming the file.
std::optional<std::string> check_reaching_inputs(const reaching_eval_options& o);

// Runs the evaluation and writes report.md, report.json and the figures into o.output.
// Returns an error message (bad input found late, a file that cannot be written) or nothing.
std::optional<std::string> run_reaching_eval(const reaching_eval_options& o);

}  // namespace maherp::eval
