// Binding predictor files to tables: accepted bindings map table labels to model labels; every
// mismatch (label, W, P, channels, kind, missing file) is refused naming the file.
#include <gtest/gtest.h>

#include <filesystem>

#include "helpers.hpp"
#include "maherp/runtime/predictor_binding.hpp"

namespace {

using namespace maherp::runtime;
namespace fs = std::filesystem;

class Binding : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("maherp_binding_test_" + std::to_string(::getpid()));
  tables t;
  void SetUp() override {
    fs::create_directories(dir);
    // Forecaster over labels label_0, label_1 (W 5, P 3); classifier over label_0..label_2 (window 4).
    auto f = maherp::test::transformer_meta(transformer_forecaster_name, 2, 8, 2, 1, 16, 5, 3);
    maherp::test::fill_random(f, 1);
    ASSERT_FALSE(write_model_file(dir / "f.safetensors", f));
    auto c = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 1, 16, 4, 12);
    maherp::test::fill_random(c, 2);
    ASSERT_FALSE(write_model_file(dir / "c.safetensors", c));
    t.channels = {{"q1", "rad"}, {"q2", "rad"}, {"q3", "rad"}};
    for (const char* n : {"other", "label_1", "label_0", "label_2"}) {
      label_table l;
      l.name = n;
      t.labels.push_back(l);
    }
    predictor_table m;
    m.kind = predictor_kind::motion;
    m.path = (dir / "f.safetensors").string();
    m.labels = {1, 2};
    m.window = 5;
    m.horizon = 3;
    predictor_table k;
    k.kind = predictor_kind::classifier;
    k.path = (dir / "c.safetensors").string();
    k.labels = {2, 3};
    t.predictors = {m, k};
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string error() {
    auto r = load_bound_predictors(t);
    EXPECT_FALSE(r) << "accepted";
    return r.error();
  }
};

TEST_F(Binding, MapsTableLabelsToModelLabels) {
  auto r = load_bound_predictors(t);
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r.value->forecasters.size(), 1u);
  ASSERT_EQ(r.value->classifiers.size(), 1u);
  const auto& fb = r.value->forecasters[0].bindings;
  ASSERT_EQ(fb.size(), 2u);
  EXPECT_EQ(fb[0].table_label, 1);  // label_1 is model label 1
  EXPECT_EQ(fb[0].model_label, 1);
  EXPECT_EQ(fb[1].table_label, 2);  // label_0 is model label 0
  EXPECT_EQ(fb[1].model_label, 0);
  const auto& cb = r.value->classifiers[0].bindings;
  EXPECT_EQ(cb[1].table_label, 3);
  EXPECT_EQ(cb[1].model_label, 2);
}

TEST_F(Binding, RefusesALabelTheModelDoesNotKnow) {
  t.predictors[0].labels = {0};
  auto e = error();
  EXPECT_NE(e.find("f.safetensors: the model has no label 'other' (it knows label_0, label_1)"), std::string::npos) << e;
}

TEST_F(Binding, RefusesAnotherWindowOrHorizon) {
  t.predictors[0].window = 6;
  EXPECT_NE(error().find("window of 6 samples but the model's W is 5"), std::string::npos);
  t.predictors[0].window = 0;  // not given: any W
  t.predictors[0].horizon = 50;
  EXPECT_NE(error().find("horizon of 50 samples but the model's P is 3"), std::string::npos);
}

TEST_F(Binding, RefusesOtherChannels) {
  t.channels[2].name = "wrist_x";
  auto e = error();
  EXPECT_NE(e.find("the model reads channels (q1, q2, q3) but the task observes (q1, q2, wrist_x)"), std::string::npos) << e;
}

TEST_F(Binding, RefusesAMissingFileAndTheWrongKind) {
  t.predictors[0].path = (dir / "none.safetensors").string();
  EXPECT_NE(error().find("none.safetensors: cannot open the model file"), std::string::npos);
  t.predictors[0].path = (dir / "c.safetensors").string();
  EXPECT_NE(error().find("is a classifier, not a forecaster"), std::string::npos);
}

}  // namespace
