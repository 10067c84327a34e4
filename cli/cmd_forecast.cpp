// `maherp forecast`: runs a forecaster along one test trajectory of a data set, prints RMSE and
// PCC per joint and, with --png, plots the forecasts (red) against the truth (black) per joint.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/dataset.hpp"
#include "maherp/runtime/model_file.hpp"
#include "maherp/runtime/predictor_scoring.hpp"
#include "maherp/runtime/predictors.hpp"
#ifdef MAHERP_HAVE_timeline
#include "maherp/timeline/plot.hpp"
#endif

namespace maherp::cli {
namespace {

namespace rt = maherp::runtime;

constexpr const char* help_text = R"(usage: maherp forecast MODEL --data DIR --label L --traj K [options]

Runs the forecaster MODEL along test trajectory K of label L: a forecast of P steps from the W
samples before every window start (s = 0, S, 2S, ... while s + W + P <= T), each compared with the
recorded samples. Prints per joint the RMSE over every forecast sample and the mean Pearson
correlation (PCC) of forecast and truth over the P steps of each forecast.

options:
  --data DIR         a data-set directory (maherp simulate's output; checksums are checked)
  --dataset D        the data set in DIR (default: the one the model was trained on, else D-0)
  --label L          the label (of the data set and of the model)
  --traj K           the K-th trajectory (from 0) of the label's test split in that data set
  --stride S         samples between window starts (default 1)
  --steps N          forecast N <= P steps instead of P
  --png OUT.png      plot, one panel per joint, the forecasts (red) over the truth (black)
  --width PX         width of the plot (default 1000); each panel is a third as high
  -h, --help         this text
)";

int fail(io& io, const std::string& message) {
  io.err << "maherp forecast: " << message << "\n";
  return exit_input_errors;
}

std::string joined(const std::vector<std::string>& xs) {
  std::string r;
  for (const auto& x : xs) r += (r.empty() ? "" : ", ") + x;
  return r;
}

#ifdef MAHERP_HAVE_timeline
// One panel per joint: the truth over the whole trajectory, then every forecast as a red run
// (non-finite points separate the runs).
rt::result<std::string> plot_forecasts(const rt::trajectory_forecasts& f,
                                       const std::vector<double>& traj,
                                       const std::vector<std::string>& joints, double dt,
                                       const std::string& what, int width) {
  namespace tl = maherp::timeline;
  const std::size_t C = joints.size(), T = traj.size() / C, P = std::size_t(f.steps), W = std::size_t(f.window);
  std::vector<tl::line_plot> panels;
  for (std::size_t j = 0; j < C; ++j) {
    tl::line_plot lp;
    lp.title = fmt::format("{}: {} (RMSE {:.3g} rad, PCC {:.4f})", joints[j], what, f.rmse[j], f.pcc[j]);
    lp.x_label = "time (s)";
    lp.y_label = joints[j] + " (rad)";
    tl::series truth{"truth", {}, {}, tl::rgb{0, 0, 0}};
    for (std::size_t t = 0; t < T; ++t) {
      truth.x.push_back(double(t) * dt);
      truth.y.push_back(traj[t * C + j]);
    }
    tl::series pred{fmt::format("forecast ({} steps from the {} samples before; {} forecasts)", P, W, f.starts.size()),
                    {}, {}, tl::rgb{220, 20, 20}};
    for (std::size_t i = 0; i < f.starts.size(); ++i) {
      if (i > 0) {
        pred.x.push_back(std::numeric_limits<double>::quiet_NaN());
        pred.y.push_back(std::numeric_limits<double>::quiet_NaN());
      }
      // Each run starts at the last history sample, so that it visibly leaves the truth there.
      const std::size_t last = f.starts[i] + W - 1;
      pred.x.push_back(double(last) * dt);
      pred.y.push_back(traj[last * C + j]);
      for (std::size_t s = 0; s < P; ++s) {
        pred.x.push_back(double(last + 1 + s) * dt);
        pred.y.push_back(f.predictions[(i * P + s) * C + j]);
      }
    }
    lp.lines = {std::move(truth), std::move(pred)};
    panels.push_back(std::move(lp));
  }
  tl::plot_options o;
  o.width = width;
  o.height = std::max(200, width * 2 / 5);
  return tl::render_line_plots(panels, o);
}
#endif

int run_forecast(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h");
  a.option("data").option("dataset").option("label").option("traj").option("stride").option("steps");
  a.option("png").option("width");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help_text;
    return exit_ok;
  }
  if (a.positional().size() != 1) throw usage_error{"give exactly one MODEL file"};
  const std::string model_path = a.positional()[0];
  auto data = a.value("data");
  auto label = a.value("label");
  auto traj = a.integer("traj", 0, 1000000000);
  if (!data) throw usage_error{"give --data DIR"};
  if (!label) throw usage_error{"give --label L"};
  if (!traj) throw usage_error{"give --traj K"};
  const int stride = int(a.integer("stride", 1, 100000).value_or(1));
  const int steps = int(a.integer("steps", 1, 4096).value_or(0));
  const int width = int(a.integer("width", 320, 8000).value_or(1000));
  auto png = a.value("png");
#ifndef MAHERP_HAVE_timeline
  if (png) throw usage_error{"--png needs the chart component (maherp::timeline), which this build left out"};
#endif

  auto file = rt::read_model_file(model_path);
  if (!file) return fail(io, file.error());
  if (auto arch = rt::metadata_string(*file.value, "architecture")) {
    const auto* info = rt::find_architecture(*arch);
    if (info && info->kind == rt::model_kind::classifier)
      return fail(io, model_path + ": architecture " + *arch +
                          " is a classifier; maherp forecast runs forecasters (transformer_forecaster, "
                          "constant_velocity, dct_ridge)");
  }
  const std::string dataset_name = a.value("dataset").value_or(rt::metadata_string(*file.value, "dataset").value_or("D-0"));
  auto model = rt::make_forecaster(std::move(*file.value), model_path);
  if (!model) return fail(io, model.error());
  rt::forecaster& f = **model.value;
  const auto& info = f.info();
  const int model_label = info.label_index(*label);
  if (model_label < 0) return fail(io, fmt::format("{}: the model has no label '{}' (it knows {})", model_path, *label, joined(info.labels)));
  if (steps > info.horizon)
    return fail(io, fmt::format("--steps {}: the model forecasts at most P = {} steps", steps, info.horizon));

  auto d = rt::load_dataset(*data, dataset_name);
  if (!d) return fail(io, d.error());
  if (d.value->joints != info.channels)
    return fail(io, fmt::format("{}: the model reads channels {} but data set {} in {} has joints {}", model_path,
                                joined(info.channels), dataset_name, *data, joined(d.value->joints)));
  const rt::dataset_label* l = d.value->find(*label);
  if (!l) {
    std::vector<std::string> names;
    for (const auto& x : d.value->labels) names.push_back(x.name);
    return fail(io, fmt::format("{}: data set {} has no label '{}' (it has {})", *data, dataset_name, *label, joined(names)));
  }
  std::vector<std::size_t> tests;
  for (std::size_t k = 0; k < l->count; ++k)
    if (l->test[k]) tests.push_back(k);
  if (std::size_t(*traj) >= tests.size())
    return fail(io, fmt::format("--traj {}: label {} has {} test trajectories in data set {} (K from 0 to {})", *traj,
                                *label, tests.size(), dataset_name, tests.empty() ? 0 : tests.size() - 1));
  const std::size_t k = tests[std::size_t(*traj)], T = d.value->samples, C = info.channels.size();
  std::vector<double> x(l->q.begin() + std::ptrdiff_t(k * T * C), l->q.begin() + std::ptrdiff_t((k + 1) * T * C));

  rt::trajectory_forecasts r;
  if (auto e = rt::forecast_along(f, x, model_label, stride, steps, r))
    return fail(io, fmt::format("{} trajectory {} of {} in {}: {}", dataset_name, k, *label, *data, *e));

  const std::string where = fmt::format("{} test trajectory {} ({}, trajectory {}, noise {} %)", *label, *traj,
                                        dataset_name, l->source[k], l->noise[k]);
  std::string png_bytes;
#ifdef MAHERP_HAVE_timeline
  if (png) {
    auto bytes = plot_forecasts(r, x, info.channels, d.value->dt, where, width);
    if (!bytes) return fail(io, "--png: " + bytes.error());
    png_bytes = std::move(*bytes.value);
  }
#endif
  io.out << fmt::format("model: {} ({}, W = {}, P = {})\n", model_path, info.architecture, info.window, info.horizon);
  io.out << fmt::format("trajectory: {}, {} samples\n", where, T);
  io.out << fmt::format("forecasts: {} of {} steps, window starts every {} samples from 0\n", r.starts.size(), r.steps,
                        stride);
  io.out << "joint  RMSE (rad)    PCC\n";
  for (std::size_t j = 0; j < C; ++j)
    io.out << fmt::format("{:<6} {:<12.6g} {:.6f}\n", info.channels[j], r.rmse[j], r.pcc[j]);
  if (png) {
    if (auto e = rt::write_file_atomically(*png, png_bytes)) {
      io.err << "maherp forecast: " << *e << "\n";
      return exit_usage;  // an unwritable output file, like every command
    }
    io.out << fmt::format("wrote {}\n", *png);
  }
  return exit_ok;
}

const registrar reg({"forecast", "run a forecaster along a test trajectory: RMSE, PCC, prediction plot", &run_forecast});

}  // namespace
}  // namespace maherp::cli
