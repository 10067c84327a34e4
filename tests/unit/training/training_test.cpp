// Training and libtorch parity: the same weights give the same outputs through Eigen and libtorch;
// a tiny training run on simulated reaches lowers the loss and writes a loadable, reproducible file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "../predictors/helpers.hpp"
#include "maherp/runtime/predictors.hpp"
#include "maherp/sim/dataset_writer.hpp"
#include "maherp/sim/generator.hpp"
#include "maherp/training/training.hpp"

namespace {

using maherp::test::choices_of;

using namespace maherp;
using namespace maherp::runtime;
namespace fs = std::filesystem;

std::vector<float> reach_like(int n, int C, double phase) {
  std::vector<float> h(std::size_t(n) * C);
  for (int t = 0; t < n; ++t)
    for (int j = 0; j < C; ++j) h[std::size_t(t) * C + j] = float(0.2 + 0.4 * std::tanh(0.03 * (t - 60) + phase * j) + 0.05 * j);
  return h;
}

// Parity on fixed inputs, with the paper's W = 100, P = 50 and realistic sizes.
// Every documented name of `maherp train`'s enum options parses and names its value back; the
// model file's and the command line's spellings stay apart where they differ (docs/models.md).
TEST(TrainOptions, EveryDocumentedNameRoundTrips) {
  const std::vector<std::string_view> kinds{"forecaster", "classifier", "baseline"};
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    auto k = training::parse_predictor_kind(kinds[i]);
    ASSERT_TRUE(k) << kinds[i];
    EXPECT_EQ(training::predictor_kind_name(*k), kinds[i]);
  }
  EXPECT_EQ(training::predictor_kind_names.size(), kinds.size());
  EXPECT_EQ(training::predictor_kind_choices, choices_of(training::predictor_kind_names));
  const std::vector<std::string_view> baselines{"dct_ridge", "constant_velocity"};
  for (std::size_t i = 0; i < baselines.size(); ++i) {
    auto b = training::parse_baseline(baselines[i]);
    ASSERT_TRUE(b) << baselines[i];
    EXPECT_EQ(training::baseline_name(*b), baselines[i]);
    EXPECT_EQ(find_architecture(baselines[i])->kind, model_kind::forecaster);
  }
  EXPECT_EQ(training::baseline_names.size(), baselines.size());
  EXPECT_EQ(training::baseline_choices, choices_of(training::baseline_names));
  const std::vector<std::string_view> schedules{"constant", "cosine"};
  for (std::size_t i = 0; i < schedules.size(); ++i) {
    auto l = training::parse_lr_schedule(schedules[i]);
    ASSERT_TRUE(l) << schedules[i];
    EXPECT_EQ(training::lr_schedule_name(*l), schedules[i]);
  }
  EXPECT_EQ(training::lr_schedule_names.size(), schedules.size());
  EXPECT_EQ(training::lr_schedule_choices, choices_of(training::lr_schedule_names));
  const std::vector<std::string_view> file{"global", "per_label", "sqrt_per_label"};
  const std::vector<std::string_view> option{"global", "per-label", "sqrt"};
  for (std::size_t i = 0; i < file.size(); ++i) {
    auto w = training::parse_loss_weighting(file[i]);
    ASSERT_TRUE(w) << file[i];
    EXPECT_EQ(training::loss_weighting_name(*w), file[i]);
    auto o = training::parse_loss_weighting_option(option[i]);
    ASSERT_TRUE(o) << option[i];
    EXPECT_EQ(*o, *w);
    EXPECT_EQ(training::loss_weighting_option_name(*o), option[i]);
  }
  EXPECT_EQ(training::parse_loss_weighting_option("sqrt"),
            training::loss_weighting::sqrt_per_label);
  EXPECT_EQ(training::loss_weighting_choices, choices_of(training::loss_weighting_names));
  EXPECT_EQ(training::loss_weighting_option_choices,
            choices_of(training::loss_weighting_option_names));
}

TEST(TrainOptions, UnknownNamesAndOtherSpellingsAreRejected) {
  for (std::string_view bad : {"", "lstm", "Forecaster", "baselines"})
    EXPECT_FALSE(training::parse_predictor_kind(bad)) << bad;
  for (std::string_view bad : {"", "ridge", "constant-velocity", "transformer_forecaster"})
    EXPECT_FALSE(training::parse_baseline(bad)) << bad;
  for (std::string_view bad : {"", "linear", "step", "Cosine"})
    EXPECT_FALSE(training::parse_lr_schedule(bad)) << bad;
  for (std::string_view bad : {"", "cubic", "per-label", "sqrt"})
    EXPECT_FALSE(training::parse_loss_weighting(bad)) << bad;
  for (std::string_view bad : {"", "cubic", "per_label", "sqrt_per_label"})
    EXPECT_FALSE(training::parse_loss_weighting_option(bad)) << bad;
}

TEST(Parity, ForecasterEigenAndTorchAgreeOverFiftySteps) {
  // Both targets at the shipped size (the second one with per-label difference scales), the
  // plain one also at a smaller size.
  for (auto [d, heads, layers, ffn, second] : {std::array{16, 2, 1, 32, 0}, std::array{32, 4, 2, 64, 0}, std::array{32, 4, 2, 64, 1}}) {
    const char* target = second ? "second_difference" : "difference";
    auto m = test::transformer_meta(transformer_forecaster_name, 3, d, heads, layers, ffn, 100, 50);
    test::fill_random(m, std::uint64_t(d), 0.15f);
    m.metadata["target"] = target;
    if (second) {
      m.metadata["delta_scaling"] = "per_label";
      m.metadata["normalisation_label_delta_std"] = json_number_list({0.01, 0.002, 0.005, 0.004, 0.02, 0.001, 0.01, 0.02, 0.0005});
    }
    auto f = make_forecaster(m, "f");
    ASSERT_TRUE(f) << f.error();
    for (int label = 0; label < 3; ++label) {
      auto h = reach_like(100, 3, 0.3 * label);
      std::vector<float> eigen(150);
      ASSERT_FALSE((*f.value)->forecast(h, label, eigen));
      auto torch = training::torch_forecast(m, h, label, 50);
      ASSERT_EQ(torch.size(), eigen.size());
      double worst = 0;
      for (std::size_t i = 0; i < eigen.size(); ++i) worst = std::max(worst, double(std::abs(eigen[i] - torch[i])));
      EXPECT_LE(worst, 1e-5) << "d " << d << " label " << label << " target " << target;
    }
  }
}

TEST(Parity, ClassifierEigenAndTorchAgreeOnWindowsAndPrefixes) {
  auto m = test::transformer_meta(transformer_classifier_name, 3, 32, 4, 2, 64, 10, 251);
  test::fill_random(m, 4, 0.2f);
  auto c = make_classifier(m, "c");
  ASSERT_TRUE(c) << c.error();
  for (int n : {10, 57, 251}) {
    auto w = reach_like(n, 3, 0.1 * n);
    std::vector<float> eigen(3);
    ASSERT_FALSE((*c.value)->classify(w, eigen));
    auto torch = training::torch_classify(m, w);
    ASSERT_EQ(torch.size(), 3u);
    for (int l = 0; l < 3; ++l) EXPECT_NEAR(eigen[l], torch[l], 1e-5) << "n " << n;
  }
}

// A tiny data set: two labels of ten reaches each, generated once.
class TinyTraining : public ::testing::Test {
 protected:
  static fs::path dir;
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("maherp_training_test_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    sim::arm_model arm;
    sim::generation_options g;
    g.labels = {"I_to_A", "I_to_C"};
    g.per_label = 10;
    auto r = sim::generate(arm, g);
    sim::write_options wo;
    wo.noise = {0};
    auto e = sim::write_dataset(dir / "data", arm, g, r, wo);
    ASSERT_FALSE(e) << *e;
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }

  static training::train_options tiny(std::string_view kind, const std::string& out) {
    training::train_options o;
    o.kind = *training::parse_predictor_kind(kind);
    o.data = dir / "data";
    o.dataset = "D-0";
    o.output = dir / out;
    o.window = 40;
    o.horizon = 10;
    o.stride = 20;
    o.epochs = 4;
    o.patience = 10;
    o.batch = 16;
    o.learning_rate = 3e-3;
    o.size = {16, 2, 1, 32};
    o.progress = false;
    o.command = "test";
    return o;
  }
  // A tiny forecaster trained for `epochs` epochs, for the --init tests to start from; its options.
  static training::train_options trained_base(const std::string& out, int epochs) {
    auto o = tiny("forecaster", out);
    o.epochs = epochs;
    training::train_report r;
    std::ostringstream sink;
    const auto e = training::train(o, r, sink);
    EXPECT_FALSE(e) << *e;
    return o;
  }
  // Trains o, which must succeed, and reads back the file it wrote.
  static model_file trained_file(const training::train_options& o) {
    training::train_report r;
    std::ostringstream sink;
    const auto e = training::train(o, r, sink);
    EXPECT_FALSE(e) << *e;
    auto f = read_model_file(o.output);
    EXPECT_TRUE(f) << f.error();
    return f ? std::move(*f.value) : model_file{};
  }
  static std::string bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};
fs::path TinyTraining::dir;

TEST_F(TinyTraining, ForecasterLowersTheLossAndWritesALoadableFile) {
  auto o = tiny("forecaster", "f.safetensors");
  o.progress = true;
  training::train_report r;
  std::ostringstream progress;
  auto e = training::train(o, r, progress);
  ASSERT_FALSE(e) << *e;
  ASSERT_GE(r.epochs.size(), 2u);
  EXPECT_LT(r.epochs.back().train_loss, r.epochs.front().train_loss);
  EXPECT_NE(progress.str().find("epoch 1/4"), std::string::npos);
  // Windows of W + P = 50 every 20 samples: 11 per trajectory, from the 9 non-test trajectories
  // of each label (one of them held out for validation); the test trajectory is never used.
  EXPECT_EQ(r.train_windows + r.validation_windows, 2u * 9u * 11u);
  EXPECT_EQ(r.validation_windows, 2u * 1u * 11u);
  // The test split's figures come after training: one test trajectory per label.
  ASSERT_EQ(r.test.size(), 2u);
  for (const auto& t : r.test) {
    EXPECT_EQ(t.trajectories, 1u);
    ASSERT_EQ(t.rmse.size(), 3u);
    for (double v : t.rmse) EXPECT_TRUE(std::isfinite(v) && v > 0);
  }
  auto f = load_forecaster(o.output);
  ASSERT_TRUE(f) << f.error();
  const auto& info = (*f.value)->info();
  EXPECT_EQ(info.labels, (std::vector<std::string>{"I_to_A", "I_to_C"}));
  EXPECT_EQ(info.channels, (std::vector<std::string>{"q1", "q2", "q3"}));
  EXPECT_EQ(info.window, 40);
  EXPECT_EQ(info.horizon, 10);
  auto file = read_model_file(o.output);
  EXPECT_EQ(file.value->metadata.at("seed"), "1");
  EXPECT_EQ(file.value->metadata.at("training_data").rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(file.value->metadata.at("training_data"), r.training_data);
}

TEST_F(TinyTraining, OneThreadGivesTheSameBytesOnRerun) {
  auto a = tiny("forecaster", "a.safetensors"), b = tiny("forecaster", "b.safetensors");
  a.epochs = b.epochs = 2;
  training::train_report ra, rb;
  std::ostringstream sink;
  ASSERT_FALSE(training::train(a, ra, sink));
  ASSERT_FALSE(training::train(b, rb, sink));
  EXPECT_EQ(bytes(a.output), bytes(b.output));
  auto c = tiny("forecaster", "c.safetensors");
  c.epochs = 2;
  c.seed = 2;
  training::train_report rc;
  ASSERT_FALSE(training::train(c, rc, sink));
  EXPECT_NE(bytes(a.output), bytes(c.output));
}

// The per-label loss weighting records, per (label, channel), s = min(delta_std, rms) of the
// training trajectories' one-step differences (floored at 1e-3 delta_std); recomputed here from
// the data set with no validation part, so that every non-test trajectory is a training one.
TEST_F(TinyTraining, PerLabelLossScalesAreEachLabelsOwnDifferenceScale) {
  auto o = tiny("forecaster", "weighted.safetensors");
  o.loss_weighting = training::loss_weighting::per_label;
  o.validation = 0;
  o.epochs = 1;
  std::ostringstream sink;
  const auto file = trained_file(o);
  EXPECT_EQ(file.metadata.at("loss_weighting"), "per_label");
  auto scale = metadata_number_list(file, "loss_delta_scale");
  auto global = metadata_number_list(file, "normalisation_delta_std");
  ASSERT_TRUE(scale && global);
  ASSERT_EQ(scale->size(), 2u * 3u);
  auto d = load_dataset(dir / "data", "D-0");
  ASSERT_TRUE(d) << d.error();
  const std::size_t T = d.value->samples;
  std::vector<double> label_sq(6, 0.0), all_sq(3, 0.0);
  std::vector<double> label_n(2, 0.0);
  for (std::size_t li = 0; li < 2; ++li) {
    const auto& l = d.value->labels[li];
    for (std::size_t k = 0; k < l.count; ++k) {
      if (l.test[k]) continue;
      for (std::size_t t = 1; t < T; ++t) {
        for (std::size_t j = 0; j < 3; ++j) {
          const double dx = l.angle(k, t, j, T) - l.angle(k, t - 1, j, T);
          label_sq[li * 3 + j] += dx * dx;
          all_sq[j] += dx * dx;
        }
        label_n[li] += 1;
      }
    }
  }
  bool some_below_global = false;
  for (std::size_t j = 0; j < 3; ++j) {
    const double g = std::sqrt(all_sq[j] / (label_n[0] + label_n[1]));
    EXPECT_NEAR((*global)[j], g, 1e-9 * g) << "channel " << j;
    for (std::size_t li = 0; li < 2; ++li) {
      const double own = std::sqrt(label_sq[li * 3 + j] / label_n[li]);
      const double want = std::min(g, std::max(own, 1e-3 * g));
      EXPECT_NEAR((*scale)[li * 3 + j], want, 1e-9 * want) << "label " << li << " channel " << j;
      some_below_global |= want < 0.9 * g;
    }
  }
  // The data has a joint that moves less in one label than overall: the weighting is not a no-op.
  EXPECT_TRUE(some_below_global);

  // --delta-scaling per-label measures the differences in the same scales (recorded as
  // normalisation_label_delta_std); it refuses a loss weighting on top of them.
  auto os = o;
  os.output = dir / "label-scaled.safetensors";
  os.loss_weighting = training::loss_weighting::global;
  os.delta_scaling = delta_scaling::per_label;
  const auto scaled = trained_file(os);
  EXPECT_EQ(scaled.metadata.at("delta_scaling"), "per_label");
  auto label_scale = metadata_number_list(scaled, "normalisation_label_delta_std");
  ASSERT_TRUE(label_scale);
  ASSERT_EQ(label_scale->size(), scale->size());
  for (std::size_t i = 0; i < scale->size(); ++i) EXPECT_NEAR((*label_scale)[i], (*scale)[i], 1e-12 * (*scale)[i]) << i;
  EXPECT_TRUE(load_forecaster(os.output)) << "the label-scaled model loads";
  auto both = os;
  both.output = dir / "both.safetensors";
  both.loss_weighting = training::loss_weighting::per_label;
  training::train_report rs;
  auto e = training::train(both, rs, sink);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("needs --loss-weighting global"), std::string::npos) << *e;
  EXPECT_FALSE(fs::exists(both.output));

  // --loss-weighting global (the default) records no scales and trains differently from the
  // same seed.
  auto og = o;
  og.output = dir / "global.safetensors";
  og.loss_weighting = training::train_options{}.loss_weighting;
  ASSERT_EQ(og.loss_weighting, training::loss_weighting::global);
  training::train_report rg;
  ASSERT_FALSE(training::train(og, rg, sink));
  auto fg = read_model_file(og.output);
  ASSERT_TRUE(fg) << fg.error();
  EXPECT_EQ(fg.value->metadata.at("loss_weighting"), "global");
  EXPECT_EQ(fg.value->metadata.count("loss_delta_scale"), 0u);
  EXPECT_NE(bytes(o.output), bytes(og.output));
  // With one label, its own scale is the global one: both weightings train the same weights (up
  // to the rounding of two ways of writing the same mean square).
  auto one = o, one_global = og;
  one.labels = one_global.labels = {"I_to_C"};
  one.output = dir / "one.safetensors";
  one_global.output = dir / "one-global.safetensors";
  training::train_report r1, r1g;
  ASSERT_FALSE(training::train(one, r1, sink));
  ASSERT_FALSE(training::train(one_global, r1g, sink));
  auto f1 = read_model_file(one.output), f1g = read_model_file(one_global.output);
  ASSERT_TRUE(f1 && f1g);
  ASSERT_EQ(f1.value->tensors.size(), f1g.value->tensors.size());
  for (std::size_t i = 0; i < f1.value->tensors.size(); ++i) {
    const auto &a = f1.value->tensors[i], &b = f1g.value->tensors[i];
    ASSERT_EQ(a.name, b.name);
    ASSERT_EQ(a.values.size(), b.values.size());
    for (std::size_t k = 0; k < a.values.size(); ++k) ASSERT_NEAR(a.values[k], b.values[k], 1e-4) << a.name << " " << k;
  }
  // Classifiers are trained on cross-entropy: no loss weighting in their metadata.
  auto oc = tiny("classifier", "weighting-classifier.safetensors");
  oc.epochs = 1;
  training::train_report rc;
  ASSERT_FALSE(training::train(oc, rc, sink));
  EXPECT_EQ(read_model_file(oc.output).value->metadata.count("loss_weighting"), 0u);
}

// --loss-weighting sqrt records the same scales s_{l,j} as per-label and trains with the square
// root of its factor: a third, different model from the same seed; with one label every factor
// is 1 and it trains what global trains.
TEST_F(TinyTraining, SqrtLossWeightingKeepsTheScalesAndSoftensTheFactor) {
  std::ostringstream sink;
  auto per_label = tiny("forecaster", "sqrt-ref-per-label.safetensors"), root = tiny("forecaster", "sqrt.safetensors"),
       global = tiny("forecaster", "sqrt-ref-global.safetensors");
  per_label.loss_weighting = training::loss_weighting::per_label;
  root.loss_weighting = training::loss_weighting::sqrt_per_label;
  for (auto* o : {&per_label, &root, &global}) o->epochs = 1;
  training::train_report r1, r2, r3;
  ASSERT_FALSE(training::train(per_label, r1, sink));
  ASSERT_FALSE(training::train(root, r2, sink));
  ASSERT_FALSE(training::train(global, r3, sink));
  auto fp = read_model_file(per_label.output), fr = read_model_file(root.output);
  ASSERT_TRUE(fp && fr);
  EXPECT_EQ(fr.value->metadata.at("loss_weighting"), "sqrt_per_label");
  EXPECT_EQ(fr.value->metadata.at("loss_delta_scale"), fp.value->metadata.at("loss_delta_scale"));
  EXPECT_NE(bytes(root.output), bytes(per_label.output));
  EXPECT_NE(bytes(root.output), bytes(global.output));
  auto one = root, one_global = global;
  one.labels = one_global.labels = {"I_to_C"};
  one.output = dir / "sqrt-one.safetensors";
  one_global.output = dir / "sqrt-one-global.safetensors";
  ASSERT_FALSE(training::train(one, r1, sink));
  ASSERT_FALSE(training::train(one_global, r3, sink));
  auto a = read_model_file(one.output), b = read_model_file(one_global.output);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a.value->tensors.size(), b.value->tensors.size());
  for (std::size_t i = 0; i < a.value->tensors.size(); ++i)
    for (std::size_t k = 0; k < a.value->tensors[i].values.size(); ++k)
      ASSERT_NEAR(a.value->tensors[i].values[k], b.value->tensors[i].values[k], 1e-4)
          << a.value->tensors[i].name;
}

// The FNV-1a 64 hash written out here (offset basis and prime of the published definition), as
// the checksum string of the data-set manifests.
std::string fnv1a64_of_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char c; in.get(c);) {
    h ^= std::uint8_t(c);
    h *= 0x100000001b3ULL;
  }
  char b[32];
  std::snprintf(b, sizeof b, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::vector<float> forecast_of(const fs::path& model, int label) {
  auto f = load_forecaster(model);
  EXPECT_TRUE(f) << f.error();
  if (!f) return {};
  auto h = reach_like(40, 3, 0.2 + 0.1 * label);
  std::vector<float> out(10 * 3);
  EXPECT_FALSE((*f.value)->forecast(h, label, out));
  return out;
}

// --init with no training step writes the init model's weights (and, on the same data and split,
// its residual covariances): the same forecasts to the bit; with a learning rate of 1e-10 one
// epoch moves no forecast by more than 1e-5. The file records where it started.
TEST_F(TinyTraining, InitWithoutTrainingReproducesTheInitModel) {
  std::ostringstream sink;
  const auto base = trained_base("init-base.safetensors", 2);
  ASSERT_TRUE(fs::exists(base.output));
  auto same = tiny("forecaster", "init-same.safetensors");
  same.init = base.output;
  same.epochs = 0;
  training::train_report rs;
  auto e = training::train(same, rs, sink);
  ASSERT_FALSE(e) << *e;
  auto a = read_model_file(base.output), b = read_model_file(same.output);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a.value->tensors.size(), b.value->tensors.size());
  for (std::size_t i = 0; i < a.value->tensors.size(); ++i) {
    EXPECT_EQ(a.value->tensors[i].name, b.value->tensors[i].name);
    EXPECT_EQ(a.value->tensors[i].shape, b.value->tensors[i].shape);
    EXPECT_EQ(a.value->tensors[i].values, b.value->tensors[i].values) << a.value->tensors[i].name;
  }
  for (int label = 0; label < 2; ++label) EXPECT_EQ(forecast_of(base.output, label), forecast_of(same.output, label));
  const auto& meta = b.value->metadata;
  EXPECT_EQ(meta.at("init_model"), "init-base.safetensors");
  EXPECT_EQ(meta.at("init_model_hash"), fnv1a64_of_file(base.output));
  EXPECT_EQ(meta.at("init_command"), "test");
  EXPECT_EQ(meta.at("best_epoch"), "0");
  EXPECT_TRUE(rs.epochs.empty());
  EXPECT_GT(rs.initial_validation_loss, 0.0);
  // The validation figures come from the validation part: one trajectory per label here.
  ASSERT_EQ(rs.validation.size(), 2u);
  for (const auto& v : rs.validation) EXPECT_EQ(v.trajectories, 1u);

  auto tiny_step = tiny("forecaster", "init-tiny-step.safetensors");
  tiny_step.init = base.output;
  tiny_step.epochs = 1;
  tiny_step.learning_rate = 1e-10;
  training::train_report rt;
  ASSERT_FALSE(training::train(tiny_step, rt, sink));
  ASSERT_EQ(rt.epochs.size(), 1u);
  for (int label = 0; label < 2; ++label) {
    auto x = forecast_of(base.output, label), y = forecast_of(tiny_step.output, label);
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], y[i], 1e-5);
  }
  EXPECT_NEAR(rt.epochs[0].validation_loss, rt.initial_validation_loss, 1e-6 * rt.initial_validation_loss);
}

// A model of the shipped recipe (second differences in per-label scales, cosine) as --init: its
// per-label scales are kept even where fewer trajectories would give others, and without a
// training step its forecasts are reproduced exactly.
TEST_F(TinyTraining, InitKeepsTheInitModelsPerLabelScales) {
  std::ostringstream sink;
  auto base = tiny("forecaster", "scaled-base.safetensors");
  base.target = forecast_target::second_difference;
  base.delta_scaling = delta_scaling::per_label;
  base.lr_schedule = training::lr_schedule::cosine;
  base.epochs = 1;
  training::train_report rb;
  ASSERT_FALSE(training::train(base, rb, sink));
  auto tuned = base;
  tuned.output = dir / "scaled-tuned.safetensors";
  tuned.init = base.output;
  tuned.epochs = 0;
  tuned.max_trajectories = 4;  // other trajectories: other per-label scales from the data
  training::train_report rt;
  auto e = training::train(tuned, rt, sink);
  ASSERT_FALSE(e) << *e;
  auto a = read_model_file(base.output), b = read_model_file(tuned.output);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a.value->metadata.at("normalisation_label_delta_std"), b.value->metadata.at("normalisation_label_delta_std"));
  EXPECT_EQ(b.value->metadata.at("target"), "second_difference");
  for (int label = 0; label < 2; ++label) EXPECT_EQ(forecast_of(base.output, label), forecast_of(tuned.output, label));
  // The data alone would have given other scales: the check above is not vacuous.
  auto fresh = tuned;
  fresh.output = dir / "scaled-fresh.safetensors";
  fresh.init.clear();
  fresh.epochs = 1;
  training::train_report rf;
  ASSERT_FALSE(training::train(fresh, rf, sink));
  EXPECT_NE(read_model_file(fresh.output).value->metadata.at("normalisation_label_delta_std"),
            a.value->metadata.at("normalisation_label_delta_std"));
}

// The normalisation of the init model is kept even where the data would give other statistics.
TEST_F(TinyTraining, InitKeepsTheInitModelsNormalisation) {
  std::ostringstream sink;
  auto base = tiny("forecaster", "norm-base.safetensors");
  base.epochs = 1;
  auto fewer = tiny("forecaster", "norm-fewer.safetensors");
  fewer.epochs = 1;
  fewer.max_trajectories = 4;
  training::train_report r;
  ASSERT_FALSE(training::train(base, r, sink));
  ASSERT_FALSE(training::train(fewer, r, sink));
  auto a = read_model_file(base.output), f = read_model_file(fewer.output);
  ASSERT_TRUE(a && f);
  ASSERT_NE(a.value->metadata.at("normalisation_mean"), f.value->metadata.at("normalisation_mean"));  // other data
  auto tuned = fewer;
  tuned.output = dir / "norm-tuned.safetensors";
  tuned.init = base.output;
  tuned.loss_weighting = training::loss_weighting::per_label;
  ASSERT_FALSE(training::train(tuned, r, sink));
  auto t = read_model_file(tuned.output);
  ASSERT_TRUE(t);
  for (const char* key : {"normalisation_mean", "normalisation_std", "normalisation_delta_std"})
    EXPECT_EQ(t.value->metadata.at(key), a.value->metadata.at(key)) << key;
  // The per-label scales are clamped against the kept delta_std: none above it.
  auto scale = metadata_number_list(*t.value, "loss_delta_scale");
  auto dsd = metadata_number_list(*t.value, "normalisation_delta_std");
  ASSERT_TRUE(scale && dsd);
  for (std::size_t i = 0; i < scale->size(); ++i) EXPECT_LE((*scale)[i], (*dsd)[i % 3]);
}

TEST_F(TinyTraining, FineTuningOnOneThreadGivesTheSameBytesOnRerun) {
  std::ostringstream sink;
  const auto base = trained_base("det-base.safetensors", 1);
  ASSERT_TRUE(fs::exists(base.output));
  training::train_report r;
  auto x = tiny("forecaster", "det-x.safetensors"), y = tiny("forecaster", "det-y.safetensors");
  for (auto* o : {&x, &y}) {
    o->init = base.output;
    o->epochs = 2;
    o->learning_rate = 1e-3;
    o->loss_weighting = training::loss_weighting::sqrt_per_label;
    ASSERT_FALSE(training::train(*o, r, sink));
  }
  EXPECT_EQ(bytes(x.output), bytes(y.output));
  EXPECT_NE(bytes(x.output), bytes(base.output));
}

// A mismatched init file is refused with its name and what differs; nothing is written.
TEST_F(TinyTraining, MismatchedInitModelIsRejected) {
  std::ostringstream sink;
  const auto base = trained_base("mis-base.safetensors", 1);
  ASSERT_TRUE(fs::exists(base.output));
  training::train_report r;
  auto classifier = tiny("classifier", "mis-classifier.safetensors");
  classifier.epochs = 1;
  ASSERT_FALSE(training::train(classifier, r, sink));
  const fs::path out = dir / "mis-out.safetensors";
  auto expect_refused = [&](training::train_options o, const std::string& what) {
    o.output = out;
    auto e = training::train(o, r, sink);
    ASSERT_TRUE(e) << what;
    EXPECT_NE(e->find(o.init.string()), std::string::npos) << *e;
    EXPECT_NE(e->find(what), std::string::npos) << *e;
    EXPECT_FALSE(fs::exists(out));
  };
  auto o = tiny("forecaster", "x");
  o.init = base.output;
  auto wider = o;
  wider.size.d_model = 32;
  wider.size.heads = 4;
  expect_refused(wider, "d_model");
  auto longer = o;
  longer.horizon = 12;
  expect_refused(longer, "horizon");
  auto fewer_labels = o;
  fewer_labels.labels = {"I_to_A"};
  expect_refused(fewer_labels, "labels");
  auto other_target = o;
  other_target.target = forecast_target::second_difference;
  expect_refused(other_target, "target");
  auto other_scaling = o;
  other_scaling.delta_scaling = delta_scaling::per_label;
  expect_refused(other_scaling, "delta_scaling global where this training has per_label");
  auto from_classifier = o;
  from_classifier.init = classifier.output;
  expect_refused(from_classifier, "architecture");
  auto missing = o;
  missing.init = dir / "no-such-model.safetensors";
  expect_refused(missing, "no-such-model.safetensors");
  auto for_classifier = tiny("classifier", "x");
  for_classifier.init = base.output;
  expect_refused(for_classifier, "--init is for forecasters only");
  auto untrained = tiny("forecaster", "x");
  untrained.epochs = 0;
  untrained.output = out;
  auto e = training::train(untrained, r, sink);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("--epochs 0 needs --init"), std::string::npos) << *e;
}

// Target second_difference starts from a zero output head, i.e. from constant-velocity
// extrapolation: after one epoch at a negligible rate the forecast is still that of the last two
// samples (closed form); at the usual rate the loss falls and the file records its target.
TEST_F(TinyTraining, SecondDifferenceTargetStartsAtConstantVelocityAndLearns) {
  auto o = tiny("forecaster", "second-still.safetensors");
  o.target = forecast_target::second_difference;
  o.epochs = 1;
  o.learning_rate = 1e-10;
  training::train_report r;
  std::ostringstream sink;
  auto e = training::train(o, r, sink);
  ASSERT_FALSE(e) << *e;
  auto f = load_forecaster(o.output);
  ASSERT_TRUE(f) << f.error();
  auto h = reach_like(40, 3, 0.2);
  std::vector<float> out(10 * 3);
  ASSERT_FALSE((*f.value)->forecast(h, 0, out));
  EXPECT_LE(test::constant_velocity_deviation(h, out, 3), 1e-5);
  auto learned = tiny("forecaster", "second.safetensors");
  learned.target = forecast_target::second_difference;
  training::train_report rl;
  ASSERT_FALSE(training::train(learned, rl, sink));
  ASSERT_GE(rl.epochs.size(), 2u);
  EXPECT_LT(rl.epochs.back().train_loss, rl.epochs.front().train_loss);
  auto file = read_model_file(learned.output);
  ASSERT_TRUE(file) << file.error();
  EXPECT_EQ(file.value->metadata.at("target"), "second_difference");
  EXPECT_EQ(file.value->metadata.at("lr_schedule"), "constant");
}

// The cosine schedule against its closed form: the full rate at the first batch, half at the
// middle of the planned batches, near 0 at the last; the constant schedule is flat. A cosine run
// records its schedule and trains differently from a constant one.
TEST_F(TinyTraining, CosineScheduleFallsFromTheRateToZero) {
  training::train_options o;
  o.learning_rate = 0.004;
  o.epochs = 4;
  o.lr_schedule = training::lr_schedule::cosine;
  EXPECT_DOUBLE_EQ(training::scheduled_learning_rate(o, 1, 0, 10), 0.004);
  EXPECT_NEAR(training::scheduled_learning_rate(o, 3, 0, 10), 0.002, 1e-15);
  EXPECT_NEAR(training::scheduled_learning_rate(o, 2, 0, 10), 0.004 * (1 + std::cos(M_PI / 4)) / 2, 1e-15);
  EXPECT_NEAR(training::scheduled_learning_rate(o, 4, 9, 10), 0.004 * (1 + std::cos(M_PI * 39 / 40)) / 2, 1e-15);
  EXPECT_LT(training::scheduled_learning_rate(o, 4, 9, 10), 0.004 * 0.01);
  o.lr_schedule = training::lr_schedule::constant;
  EXPECT_DOUBLE_EQ(training::scheduled_learning_rate(o, 4, 9, 10), 0.004);

  auto a = tiny("forecaster", "constant.safetensors"), b = tiny("forecaster", "cosine.safetensors");
  a.epochs = b.epochs = 2;
  b.lr_schedule = training::lr_schedule::cosine;
  training::train_report ra, rb;
  std::ostringstream sink;
  ASSERT_FALSE(training::train(a, ra, sink));
  ASSERT_FALSE(training::train(b, rb, sink));
  auto fa = read_model_file(a.output), fb = read_model_file(b.output);
  ASSERT_TRUE(fa && fb);
  EXPECT_EQ(fb.value->metadata.at("lr_schedule"), "cosine");
  // The first batch has the same rate in both runs, the rest a lower one with cosine.
  EXPECT_NE(fa.value->find("output.weight")->values, fb.value->find("output.weight")->values);
}

TEST_F(TinyTraining, ClassifierLowersTheLossAndWritesALoadableFile) {
  auto o = tiny("classifier", "c.safetensors");
  o.classes = {"reach_a", "reach_c"};
  o.epochs = 5;
  training::train_report r;
  std::ostringstream sink;
  auto e = training::train(o, r, sink);
  ASSERT_FALSE(e) << *e;
  EXPECT_LT(r.epochs.back().train_loss, r.epochs.front().train_loss);
  auto c = load_classifier(o.output);
  ASSERT_TRUE(c) << c.error();
  EXPECT_EQ((*c.value)->info().labels, (std::vector<std::string>{"reach_a", "reach_c"}));
  EXPECT_EQ((*c.value)->info().max_length, 251);
  EXPECT_NEAR((*c.value)->prior()[0] + (*c.value)->prior()[1], 1.0, 1e-6);
}

TEST_F(TinyTraining, RidgeBaselineFitsItsTrainingWindowsBetterThanHoldingTheLastSample) {
  // With no validation part every non-test trajectory is training data, and least squares cannot
  // do worse on it than the zero weights, which hold the last sample.
  auto o = tiny("baseline", "ridge.safetensors");
  o.validation = 0;
  training::train_report r;
  std::ostringstream sink;
  auto e = training::train(o, r, sink);
  ASSERT_FALSE(e) << *e;
  auto f = load_forecaster(o.output);
  ASSERT_TRUE(f) << f.error();
  auto d = load_dataset(dir / "data", "D-0");
  ASSERT_TRUE(d) << d.error();
  double ridge = 0, hold = 0;
  for (int li = 0; li < 2; ++li) {
    const auto& l = d.value->labels[std::size_t(li)];
    for (std::size_t k = 0; k < l.count; ++k) {
      if (l.test[k]) continue;
      for (std::size_t s = 0; s + 50 <= 251; s += 20) {
        std::vector<float> h(40 * 3), out(10 * 3);
        for (std::size_t t = 0; t < 40; ++t)
          for (std::size_t j = 0; j < 3; ++j) h[t * 3 + j] = float(l.angle(k, s + t, j, 251));
        ASSERT_FALSE((*f.value)->forecast(h, li, out));
        for (std::size_t t = 0; t < 10; ++t)
          for (std::size_t j = 0; j < 3; ++j) {
            const double y = l.angle(k, s + 40 + t, j, 251);
            ridge += (out[t * 3 + j] - y) * (out[t * 3 + j] - y);
            hold += (h[39 * 3 + j] - y) * (h[39 * 3 + j] - y);
          }
      }
    }
  }
  EXPECT_LT(ridge, 0.5 * hold);
  EXPECT_EQ(read_model_file(o.output).value->metadata.at("basis"), "8");
}

TEST_F(TinyTraining, ConstantVelocityBaselineGetsItsResidualCovariance) {
  auto o = tiny("baseline", "cv.safetensors");
  o.baseline = training::baseline::constant_velocity;
  training::train_report r;
  std::ostringstream sink;
  ASSERT_FALSE(training::train(o, r, sink));
  auto f = load_forecaster(o.output);
  ASSERT_TRUE(f) << f.error();
  auto s = (*f.value)->residual_covariance(0);
  EXPECT_GT(s[0], 0.0f);
  EXPECT_LT(s[0], 1e-4f);  // one-step residuals of smooth reaches sampled at 4 ms are tiny
}

TEST_F(TinyTraining, BadInputIsReportedAndNothingIsWritten) {
  std::ostringstream sink;
  training::train_report r;
  auto o = tiny("forecaster", "bad.safetensors");
  o.labels = {"I_to_A", "B_to_C"};
  auto e = training::train(o, r, sink);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("no label 'B_to_C'"), std::string::npos) << *e;
  o = tiny("forecaster", "bad.safetensors");
  o.data = dir / "missing";
  e = training::train(o, r, sink);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("missing"), std::string::npos) << *e;
  o = tiny("forecaster", "bad.safetensors");
  o.window = 245;
  e = training::train(o, r, sink);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("W + P = 255 is longer than the trajectories"), std::string::npos) << *e;
  o = tiny("forecaster", "bad.safetensors");
  volatile bool stop = true;
  e = training::train(o, r, sink, &stop);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("interrupted: nothing written"), std::string::npos) << *e;
  EXPECT_FALSE(fs::exists(dir / "bad.safetensors"));
}

}  // namespace
