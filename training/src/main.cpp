// maherp-train: the training tool behind `maherp train` (a separate executable, so that the
// maherp tool itself never loads libtorch).
#include <unistd.h>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "args.hpp"
#include "maherp/training/training.hpp"

namespace {

volatile bool interrupted = false;
extern "C" void on_interrupt(int) { interrupted = true; }

constexpr const char* usage = R"(usage: maherp train forecaster|classifier|baseline --data DIR --dataset D -o MODEL [options]

Trains a predictor on the training split of a data set written by `maherp simulate` (a
validation part of it for early stopping; the test split is never read) and writes MODEL
atomically (docs/models.md).

options:
  --data DIR             data-set directory (maherp simulate --out DIR)
  --dataset D            D-0, D-10, D-30, D-50 or D-0-10-30 (default D-0)
  --labels L1,L2,...     labels to train on (default: every label of the data set)
  --classes C1,C2,...    classifier: class name of each label, in order (default: the labels)
  -o MODEL               the model file to write
  --window W --horizon P forecasters: history and forecast lengths (default 100, 50)
  --classifier-window N  classifier: the sliding window (default 10)
  --stride S             samples between training windows (default 10)
  --epochs N             at most N epochs (default 20; 0 with --init: no training step);
                         --patience N: stop after N without a better validation loss (default 3)
  --batch B              batch size (default 64)
  --lr X                 Adam learning rate (default 0.001; --learning-rate X is the same)
  --lr-schedule S        constant (default) or cosine (from --lr to 0 over the planned epochs)
  --delta-scaling S      forecaster: global (default; differences in units of each channel's
                         scale) or per-label (in units of each label's own scale per channel)
  --target T             forecaster: difference (default; the head predicts the normalised
                         one-step difference) or second-difference (its change from the last
                         difference; the untrained model extrapolates at constant velocity)
                         The shipped D-0 forecaster: --target second-difference
                         --delta-scaling per-label --lr-schedule cosine (docs/models.md)
  --loss-weighting K     forecaster: global (default), per-label (each label's residuals
                         divided by its own scale of one-step differences) or sqrt (by the
                         square root of that factor); docs/models.md
  --init MODEL           forecaster: start from MODEL's weights and keep its normalisation
                         (same architecture, sizes, W, P, channels, labels, target and
                         difference scaling); early stopping
                         keeps MODEL's weights when no epoch lowers its validation loss
  --d-model D --heads H --layers N --ffn F   Transformer size (default 32, 4, 2, 64)
  --baseline NAME        baseline: dct_ridge (default) or constant_velocity
  --basis K --ridge L    dct_ridge: DCT coefficients per channel (default 8), penalty (1e-6)
  --validation F         fraction of the training trajectories held out (default 0.1)
  --max-trajectories N   use at most N training trajectories per label (default all)
  --seed S               seed of initialisation, split and batches (default 1)
  --threads K            libtorch threads (default 1: the same result on every rerun)
  -q                     no progress bar
)";

int usage_error(const std::string& why) {
  std::cerr << "maherp train: " << why << "\n\n" << usage;
  return 2;
}

// The flags and options of maherp-train, read by the maherp tool's argument reader.
maherp::cli::args declared_args() {
  maherp::cli::args a;
  a.flag("help", "h").flag("q", "q");
  a.output_option();
  a.option("data").option("dataset").option("labels").option("classes");
  a.option("window").option("horizon").option("classifier-window").option("stride");
  a.option("epochs").option("patience").option("batch").option("lr").option("lr-schedule");
  a.option("delta-scaling").option("target").option("loss-weighting").option("init");
  a.option("d-model").option("heads").option("layers").option("ffn");
  a.option("baseline").option("basis").option("ridge");
  a.option("validation").option("max-trajectories").option("seed").option("threads");
  a.alias("learning-rate", "lr");
  return a;
}

// The value of option `name`, one of `choices` as `parse` reads them; throws usage_error, worded
// "option --NAME needs CHOICES, not 'VALUE'", for any other.
template <class parser>
auto choice(const maherp::cli::args& a, std::string_view name, parser&& parse,
            std::string_view choices) -> decltype(parse(std::string_view())) {
  auto v = a.value(name);
  if (!v) return std::nullopt;
  auto x = parse(*v);
  if (!x)
    throw maherp::cli::usage_error{"option --" + std::string(name) + " needs " +
                                   std::string(choices) + ", not '" + *v + "'"};
  return x;
}

// Reads the options into `o` (the kind and the baseline aside); throws usage_error.
void read_options(const maherp::cli::args& a, maherp::training::train_options& o) {
  using namespace maherp;
  auto whole = [&](const char* name, int& dst, std::int64_t lo, std::int64_t hi) {
    if (auto v = a.integer(name, lo, hi)) dst = int(*v);
  };
  auto number = [&](const char* name, double& dst, double lo, double hi) {
    if (auto v = a.number(name, lo, hi)) dst = *v;
  };
  if (auto v = a.value("data")) o.data = *v;
  if (auto v = a.value("dataset")) o.dataset = *v;
  if (auto v = a.list("labels")) o.labels = *v;
  if (auto v = a.list("classes")) o.classes = *v;
  if (auto v = a.output()) o.output = *v;
  whole("window", o.window, 1, 4096);
  whole("horizon", o.horizon, 1, 4096);
  whole("classifier-window", o.classifier_window, 1, 4096);
  whole("stride", o.stride, 1, 4096);
  whole("epochs", o.epochs, 0, 100000);
  whole("patience", o.patience, 1, 100000);
  whole("batch", o.batch, 1, 65536);
  number("lr", o.learning_rate, 1e-12, 10);
  if (auto v = a.value("init")) o.init = *v;
  if (auto v = choice(a, "lr-schedule", training::parse_lr_schedule, training::lr_schedule_choices))
    o.lr_schedule = *v;
  if (auto v = choice(a, "delta-scaling", runtime::parse_delta_scaling_option,
                      runtime::delta_scaling_option_choices))
    o.delta_scaling = *v;
  if (auto v = choice(a, "target", runtime::parse_forecast_target_option,
                      runtime::forecast_target_option_choices))
    o.target = *v;
  if (auto v = choice(a, "loss-weighting", training::parse_loss_weighting_option,
                      training::loss_weighting_option_choices))
    o.loss_weighting = *v;
  whole("d-model", o.size.d_model, 1, 1024);
  whole("heads", o.size.heads, 1, 64);
  whole("layers", o.size.layers, 1, 16);
  whole("ffn", o.size.ffn, 1, 8192);
  whole("basis", o.basis, 1, 4096);
  number("ridge", o.ridge, 0, 1e9);
  number("validation", o.validation, 0, 0.9);
  whole("max-trajectories", o.max_trajectories, 0, 1 << 30);
  if (auto v = a.integer("seed", 0, 2147483647)) o.seed = std::uint64_t(*v);
  whole("threads", o.threads, 1, 256);
  o.progress = !a.has("q");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace maherp::training;
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "train") args.erase(args.begin());  // when run as `maherp train`
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << usage;
    return args.empty() ? 2 : 0;
  }
  train_options o;
  o.command = "maherp train";
  for (auto a : args) o.command += " " + std::string(a);
  maherp::cli::args a = declared_args();
  try {
    a.parse(args);
    if (a.has("help")) {
      std::cout << usage;
      return 0;
    }
    if (a.positional().size() != 1)
      throw maherp::cli::usage_error{"train takes one of forecaster, classifier or baseline"};
    read_options(a, o);
  } catch (const maherp::cli::usage_error& e) {
    return usage_error(e.message);
  }
  if (o.data.empty()) return usage_error("--data DIR is required");
  if (o.output.empty()) return usage_error("-o MODEL is required");
  // An unknown kind, or an unknown baseline for `train baseline`, is bad input (exit 1) rather
  // than bad usage, as before the shared reader; --baseline is not read for the other kinds.
  const std::string& kind = a.positional()[0];
  if (auto k = parse_predictor_kind(kind)) {
    o.kind = *k;
  } else {
    std::cerr << "maherp train: unknown predictor kind '" << kind << "' (" << predictor_kind_choices
              << ")\n";
    return 1;
  }
  if (auto b = a.value("baseline"); b && o.kind == predictor_kind::baseline) {
    if (auto p = parse_baseline(*b)) {
      o.baseline = *p;
    } else {
      std::cerr << "maherp train: unknown baseline '" << *b << "' (" << baseline_choices << ")\n";
      return 1;
    }
  }
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  o.progress_in_place = isatty(2);
  train_report report;
  if (auto e = train(o, report, std::cerr, &interrupted)) {
    std::cerr << "maherp train: " << *e << "\n";
    return 1;
  }
  std::cerr << "maherp train: wrote " << o.output.string() << " (" << report.train_windows
            << " training and " << report.validation_windows << " validation "
            << (o.kind == predictor_kind::classifier ? "trajectories" : "windows");
  if (!o.init.empty()) std::cerr << "; from " << o.init.string() << ", validation loss " << report.initial_validation_loss;
  if (!report.epochs.empty())
    std::cerr << "; best epoch " << report.best_epoch << " of " << report.epochs.size() << ", validation loss "
              << (report.best_epoch > 0 ? report.epochs[std::size_t(report.best_epoch - 1)].validation_loss
                                        : report.initial_validation_loss)
              << ", " << report.epochs.back().seconds << " s per epoch";
  std::cerr << ")\n";
  // The figures of the validation part (which may select a variant) and of the test split (which
  // only reports); docs/models.md says how they are computed.
  for (const auto* figures : {&report.validation, &report.test}) {
    for (const auto& t : *figures) {
      std::cerr << "  " << (figures == &report.test ? "test" : "validation") << " " << t.label << " (" << t.trajectories
                << " trajectories):";
      if (o.kind == predictor_kind::classifier) {
        std::cerr << " accuracy " << t.vote_accuracy << " (majority of " << o.classifier_window << "-sample windows), "
                  << t.prefix_accuracy << " (whole trajectory)";
      } else {
        std::cerr << " RMSE";
        for (double v : t.rmse) std::cerr << " " << v;
        std::cerr << " rad, PCC";
        for (double v : t.pcc) std::cerr << " " << v;
      }
      std::cerr << "\n";
    }
  }
  return 0;
}
