// The options of `maherp train` that are one of a few names: an enum each, with the names the
// model file records and, where the command line spells them otherwise, the names it takes
// (docs/models.md). The model file's names are never accepted on the command line where the two
// differ, nor the command line's in a file.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "maherp/runtime/option_names.hpp"
#include "maherp/runtime/predictors.hpp"

namespace maherp::training {

// What `maherp train` trains: its first argument.
enum class predictor_kind { forecaster, classifier, baseline };
inline constexpr std::array<std::string_view, 3> predictor_kind_names{"forecaster", "classifier",
                                                                      "baseline"};
inline constexpr std::string_view predictor_kind_choices = "forecaster, classifier or baseline";
inline std::optional<predictor_kind> parse_predictor_kind(std::string_view name) {
  return runtime::parse_option_name<predictor_kind>(predictor_kind_names, name);
}
inline std::string_view predictor_kind_name(predictor_kind k) {
  return runtime::option_name(predictor_kind_names, k);
}

// The baseline `maherp train baseline` fits (--baseline): its architecture's name.
enum class baseline { dct_ridge, constant_velocity };
inline constexpr std::array<std::string_view, 2> baseline_names{runtime::dct_ridge_name,
                                                                runtime::constant_velocity_name};
inline constexpr std::string_view baseline_choices = "dct_ridge or constant_velocity";
inline std::optional<baseline> parse_baseline(std::string_view name) {
  return runtime::parse_option_name<baseline>(baseline_names, name);
}
inline std::string_view baseline_name(baseline b) {
  return runtime::option_name(baseline_names, b);
}

// The learning-rate schedule (--lr-schedule, metadata "lr_schedule"): the same names in both.
enum class lr_schedule { constant, cosine };
inline constexpr std::array<std::string_view, 2> lr_schedule_names{"constant", "cosine"};
inline constexpr std::string_view lr_schedule_choices = "constant or cosine";
inline std::optional<lr_schedule> parse_lr_schedule(std::string_view name) {
  return runtime::parse_option_name<lr_schedule>(lr_schedule_names, name);
}
inline std::string_view lr_schedule_name(lr_schedule s) {
  return runtime::option_name(lr_schedule_names, s);
}

// How the forecaster loss weighs each label's residuals (metadata "loss_weighting", read by
// training only; --loss-weighting spells per_label "per-label" and sqrt_per_label "sqrt").
enum class loss_weighting { global, per_label, sqrt_per_label };
inline constexpr std::array<std::string_view, 3> loss_weighting_names{"global", "per_label",
                                                                      "sqrt_per_label"};
inline constexpr std::array<std::string_view, 3> loss_weighting_option_names{"global", "per-label",
                                                                             "sqrt"};
inline constexpr std::string_view loss_weighting_choices = "global, per_label or sqrt_per_label";
inline constexpr std::string_view loss_weighting_option_choices = "global, per-label or sqrt";
// A metadata value; empty for any other name (the command line's spellings included).
inline std::optional<loss_weighting> parse_loss_weighting(std::string_view name) {
  return runtime::parse_option_name<loss_weighting>(loss_weighting_names, name);
}
inline std::string_view loss_weighting_name(loss_weighting w) {
  return runtime::option_name(loss_weighting_names, w);
}
// A value of --loss-weighting; empty for any other name.
inline std::optional<loss_weighting> parse_loss_weighting_option(std::string_view name) {
  return runtime::parse_option_name<loss_weighting>(loss_weighting_option_names, name);
}
inline std::string_view loss_weighting_option_name(loss_weighting w) {
  return runtime::option_name(loss_weighting_option_names, w);
}

}  // namespace maherp::training
