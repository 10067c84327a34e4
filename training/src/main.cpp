// maherp-train: the training tool behind `maherp train` (a separate executable, so that the
// maherp tool itself never loads libtorch).
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>
#include <unistd.h>
#include <vector>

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

std::vector<std::string> split_list(std::string_view s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t c = s.find(',', start);
    if (c == std::string_view::npos) c = s.size();
    if (c > start) out.emplace_back(s.substr(start, c - start));
    start = c + 1;
  }
  return out;
}

bool parse_int(std::string_view s, long lo, long hi, int& out) {
  char* end = nullptr;
  std::string t(s);
  long v = std::strtol(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0' || v < lo || v > hi) return false;
  out = int(v);
  return true;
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
  o.kind = std::string(args[0]);
  o.command = "maherp train";
  for (auto a : args) o.command += " " + std::string(a);
  for (std::size_t i = 1; i < args.size(); ++i) {
    std::string_view a = args[i];
    if (a == "-q") {
      o.progress = false;
      continue;
    }
    if (i + 1 >= args.size()) return usage_error("option " + std::string(a) + " needs a value");
    std::string_view v = args[++i];
    auto integer = [&](int& dst, long lo, long hi) {
      if (!parse_int(v, lo, hi, dst))
        throw std::string("option " + std::string(a) + " needs a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "], not '" + std::string(v) + "'");
    };
    auto number = [&](double& dst, double lo, double hi) {
      char* end = nullptr;
      std::string t(v);
      double x = std::strtod(t.c_str(), &end);
      if (t.empty() || *end != '\0' || !(x >= lo && x <= hi))
        throw std::string("option " + std::string(a) + " needs a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not '" +
                          std::string(v) + "'");
      dst = x;
    };
    try {
      int seed = 0;
      if (a == "--data") o.data = std::string(v);
      else if (a == "--dataset") o.dataset = std::string(v);
      else if (a == "--labels") o.labels = split_list(v);
      else if (a == "--classes") o.classes = split_list(v);
      else if (a == "-o") o.output = std::string(v);
      else if (a == "--window") integer(o.window, 1, 4096);
      else if (a == "--horizon") integer(o.horizon, 1, 4096);
      else if (a == "--classifier-window") integer(o.classifier_window, 1, 4096);
      else if (a == "--stride") integer(o.stride, 1, 4096);
      else if (a == "--epochs") integer(o.epochs, 0, 100000);
      else if (a == "--patience") integer(o.patience, 1, 100000);
      else if (a == "--batch") integer(o.batch, 1, 65536);
      else if (a == "--lr" || a == "--learning-rate") number(o.learning_rate, 1e-12, 10);
      else if (a == "--init") o.init = std::string(v);
      else if (a == "--lr-schedule") {
        if (v != "constant" && v != "cosine") throw std::string("option --lr-schedule needs constant or cosine, not '" + std::string(v) + "'");
        o.lr_schedule = std::string(v);
      } else if (a == "--delta-scaling") {
        if (v != "global" && v != "per-label")
          throw std::string("option --delta-scaling needs global or per-label, not '" + std::string(v) + "'");
        o.delta_scaling = v == "per-label" ? "per_label" : "global";
      } else if (a == "--target") {
        if (v != "difference" && v != "second-difference")
          throw std::string("option --target needs difference or second-difference, not '" + std::string(v) + "'");
        o.target = v == "second-difference" ? "second_difference" : "difference";
      }
      else if (a == "--d-model") integer(o.size.d_model, 1, 1024);
      else if (a == "--heads") integer(o.size.heads, 1, 64);
      else if (a == "--layers") integer(o.size.layers, 1, 16);
      else if (a == "--ffn") integer(o.size.ffn, 1, 8192);
      else if (a == "--baseline") o.baseline = std::string(v);
      else if (a == "--loss-weighting") {
        if (v != "per-label" && v != "global" && v != "sqrt")
          throw std::string("option --loss-weighting needs global, per-label or sqrt, not '" + std::string(v) + "'");
        o.loss_weighting = v == "per-label" ? "per_label" : v == "sqrt" ? "sqrt_per_label" : "global";
      }
      else if (a == "--basis") integer(o.basis, 1, 4096);
      else if (a == "--ridge") number(o.ridge, 0, 1e9);
      else if (a == "--validation") number(o.validation, 0, 0.9);
      else if (a == "--max-trajectories") integer(o.max_trajectories, 0, 1 << 30);
      else if (a == "--seed") {
        integer(seed, 0, 2147483647);
        o.seed = std::uint64_t(seed);
      } else if (a == "--threads") integer(o.threads, 1, 256);
      else return usage_error("unknown option " + std::string(a));
    } catch (const std::string& why) {
      return usage_error(why);
    }
  }
  if (o.data.empty()) return usage_error("--data DIR is required");
  if (o.output.empty()) return usage_error("-o MODEL is required");
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  o.progress_in_place = isatty(2);
  train_report report;
  if (auto e = train(o, report, std::cerr, &interrupted)) {
    std::cerr << "maherp train: " << *e << "\n";
    return 1;
  }
  std::cerr << "maherp train: wrote " << o.output.string() << " (" << report.train_windows << " training and "
            << report.validation_windows << " validation " << (o.kind == "classifier" ? "trajectories" : "windows");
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
      if (o.kind == "classifier") {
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
