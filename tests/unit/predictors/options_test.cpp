// The forecaster options that model files record (target, delta_scaling): every documented name
// parses and names its value back, in the file's spelling and the command line's, and neither
// parser takes the other's spelling (docs/models.md, docs/cli.md).
#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "helpers.hpp"
#include "maherp/runtime/predictors.hpp"

namespace {

using namespace maherp::runtime;
using maherp::test::choices_of;

TEST(ForecastTarget, EveryDocumentedNameRoundTrips) {
  const std::vector<std::string_view> file{"difference", "second_difference"};
  const std::vector<std::string_view> option{"difference", "second-difference"};
  ASSERT_EQ(forecast_target_names.size(), file.size());
  for (std::size_t i = 0; i < file.size(); ++i) {
    auto t = parse_forecast_target(file[i]);
    ASSERT_TRUE(t) << file[i];
    EXPECT_EQ(forecast_target_name(*t), file[i]);
    auto o = parse_forecast_target_option(option[i]);
    ASSERT_TRUE(o) << option[i];
    EXPECT_EQ(*o, *t);
    EXPECT_EQ(forecast_target_option_name(*o), option[i]);
  }
  EXPECT_EQ(parse_forecast_target("second_difference"), forecast_target::second_difference);
  EXPECT_EQ(forecast_target_choices, choices_of(forecast_target_names));
  EXPECT_EQ(forecast_target_option_choices, choices_of(forecast_target_option_names));
}

TEST(ForecastTarget, UnknownAndOtherSpellingsAreRejected) {
  for (std::string_view bad : {"", "jerk", "Difference", "second-difference", "difference "})
    EXPECT_FALSE(parse_forecast_target(bad)) << bad;
  for (std::string_view bad : {"", "jerk", "second_difference"})
    EXPECT_FALSE(parse_forecast_target_option(bad)) << bad;
}

TEST(DeltaScaling, EveryDocumentedNameRoundTrips) {
  const std::vector<std::string_view> file{"global", "per_label"};
  const std::vector<std::string_view> option{"global", "per-label"};
  ASSERT_EQ(delta_scaling_names.size(), file.size());
  for (std::size_t i = 0; i < file.size(); ++i) {
    auto s = parse_delta_scaling(file[i]);
    ASSERT_TRUE(s) << file[i];
    EXPECT_EQ(delta_scaling_name(*s), file[i]);
    auto o = parse_delta_scaling_option(option[i]);
    ASSERT_TRUE(o) << option[i];
    EXPECT_EQ(*o, *s);
    EXPECT_EQ(delta_scaling_option_name(*o), option[i]);
  }
  EXPECT_EQ(parse_delta_scaling("per_label"), delta_scaling::per_label);
  EXPECT_EQ(delta_scaling_choices, choices_of(delta_scaling_names));
  EXPECT_EQ(delta_scaling_option_choices, choices_of(delta_scaling_option_names));
}

TEST(DeltaScaling, UnknownAndOtherSpellingsAreRejected) {
  for (std::string_view bad : {"", "per-joint", "per-label", "GLOBAL"})
    EXPECT_FALSE(parse_delta_scaling(bad)) << bad;
  for (std::string_view bad : {"", "per-joint", "per_label"})
    EXPECT_FALSE(parse_delta_scaling_option(bad)) << bad;
}

// A file's value: the default when the key is absent, empty for a value of neither table (the
// command line's spellings included).
TEST(ForecasterMetadata, AbsentKeysMeanTheDefaultsAndCliSpellingsAreRefused) {
  model_file m;
  EXPECT_EQ(forecaster_target(m), forecast_target::difference);
  EXPECT_EQ(forecaster_delta_scaling(m), delta_scaling::global);
  m.metadata["target"] = "second_difference";
  m.metadata["delta_scaling"] = "per_label";
  EXPECT_EQ(forecaster_target(m), forecast_target::second_difference);
  EXPECT_EQ(forecaster_delta_scaling(m), delta_scaling::per_label);
  m.metadata["target"] = "second-difference";
  m.metadata["delta_scaling"] = "per-label";
  EXPECT_FALSE(forecaster_target(m));
  EXPECT_FALSE(forecaster_delta_scaling(m));
}

}  // namespace
