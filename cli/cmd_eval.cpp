// `maherp eval forecast|classify|end-to-end|all`: the paper's evaluation on the reaching data
// (maherp::eval), with a progress bar; the task's tables come from compiling tasks/reaching.task.
#include <fmt/format.h>

#include "args.hpp"
#include "commands.hpp"
#include "progress_bar.hpp"
#include "front_end.hpp"
#include "maherp/compiler/lower.hpp"
#include "maherp/eval/reaching.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help_text = R"(usage: maherp eval forecast|classify|end-to-end|all --data DIR --models DIR -o REPORT_DIR [options]

Reproduces the MA-HERP paper's evaluation on a reaching data set (docs/evaluation.md) and writes
REPORT_DIR/report.md (the paper's tables, our value beside the paper's), REPORT_DIR/report.json
(every number) and the figures (PNG).

  --data DIR          a data set directory written by `maherp simulate` (needs a test split)
  --dataset NAME      evaluate this data set only (D-0, D-0-10-30, ...); default D-0 and D-0-10-30,
                      those the data has; may be a comma-separated list
  --models DIR        forecaster-<set>.safetensors, ridge-<set>, constant-velocity-<set>,
                      classifier-{I_to_ABC,A_to_BC,B_to_AC,C_to_AB}-<set>, each trained on <set>
                      of this data (its recorded training_data checksum is compared)
  -o, --output DIR    the report directory (created)
  --task FILE         the reaching task for the end-to-end filter (default tasks/reaching.task)
  --forecasters LIST  forecast rows: transformer,dct_ridge,constant_velocity (default all)
  --stride N          forecast windows every N samples (default 1)
  --class-stride N    classifier windows every N samples (default 1)
  --prefix-step N     prefix lengths every N samples (default 10)
  --reaches N         reaches of the end-to-end accuracy run (default 1000)
  --table-reaches N   reaches of the end-to-end table (default 15)
  --noise P1,P2,...   noise levels of the end-to-end run (default 0,10,30)
  --loop-stride N     the majority-vote loop forecasts every N samples (default 1)
  --dynamics M        the filter's dynamics evidence: ridge (default), transformer,
                      constant-velocity or none
  --dynamics-floor N  per sample, the dynamics evidence moves two labels' odds by at most N
                      nats (default 5)
  --dynamics-weight W each sample's dynamics evidence counts W times (default 0.05)
  --generalisation DIR  also evaluate a data set of `maherp simulate --targets uniform`
  --seed S            seed of the end-to-end chain and its noise (default 1)
  --model-set NAME    evaluate every data set with the models of data set NAME
                      (`<stem>-NAME.safetensors`, e.g. the D-0-10-30 models on D-50); their
                      training data is checked against data set NAME of --data
  --other-data        accept models trained on other data (no training_data check): how they
                      carry over to a new data set
  --no-timing         read no clock (times reported as 0): the report is byte-identical on rerun
  -q                  no progress bar

Exit status: 0 written; 1 bad input (a missing model, a data set without a test split, a model
trained on other data: said before any work starts); 2 bad usage.
)";

int run_eval(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("q", "q").flag("no-timing").flag("other-data");
  a.output_option();
  a.option("data").option("dataset").option("models").option("task").option("stride").option("forecasters");
  a.option("class-stride").option("prefix-step").option("reaches").option("table-reaches");
  a.option("noise").option("loop-stride").option("dynamics").option("dynamics-floor").option("dynamics-weight").option("generalisation").option("seed").option("model-set");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help_text;
    return exit_ok;
  }
  if (a.positional().size() != 1)
    throw usage_error{"eval takes one of forecast, classify, end-to-end, all"};
  const std::string what = a.positional()[0];
  eval::reaching_eval_options o;
  o.forecast = what == "forecast" || what == "all";
  o.classify = what == "classify" || what == "all";
  o.end_to_end = what == "end-to-end" || what == "all";
  if (!o.forecast && !o.classify && !o.end_to_end)
    throw usage_error{fmt::format("unknown evaluation '{}': use forecast, classify, end-to-end or all", what)};
  auto data = a.value("data");
  auto models = a.value("models");
  auto out = a.output();
  if (!data) throw usage_error{"eval needs --data DIR"};
  if (!models) throw usage_error{"eval needs --models DIR"};
  if (!out) throw usage_error{"eval needs -o REPORT_DIR"};
  o.data = *data;
  o.models = *models;
  o.output = *out;
  if (auto d = a.list("dataset")) o.datasets = *d;
  if (auto f = a.list("forecasters")) o.forecasters = *f;
  if (auto n = a.integer("stride", 1, 100000)) o.stride = int(*n);
  if (auto n = a.integer("class-stride", 1, 100000)) o.class_stride = int(*n);
  if (auto n = a.integer("prefix-step", 1, 100000)) o.prefix_step = int(*n);
  if (auto n = a.integer("reaches", 1, 1000000)) o.reaches = int(*n);
  if (auto n = a.integer("table-reaches", 0, 1000000)) o.table_reaches = int(*n);
  if (auto n = a.integer("loop-stride", 1, 100000)) o.loop_stride = int(*n);
  if (auto v = a.integer_list("noise", 0, 100)) {
    o.noise.clear();
    for (auto p : *v) o.noise.push_back(int(p));
  }
  // An unknown dynamics model is bad input of the end-to-end run (exit 1, after the inputs'
  // checks), not bad usage, and is not looked at by the other parts.
  std::optional<std::string> unknown_dynamics;
  if (auto d = a.value("dynamics")) {
    if (auto m = eval::parse_dynamics_model(*d)) {
      o.dynamics = *m;
    } else {
      unknown_dynamics = *d;
      o.dynamics = eval::dynamics_model::none;  // needs no model, as the unknown name did
    }
  }
  if (auto f = a.number("dynamics-floor", 0, 1e9)) o.dynamics_floor = *f;
  if (auto w = a.number("dynamics-weight", 0, 1e9)) o.dynamics_weight = *w;
  if (auto g = a.value("generalisation")) o.generalisation = *g;
  if (auto s = a.unsigned_integer("seed")) o.seed = *s;
  o.timing = !a.has("no-timing");
  o.check_training_data = !a.has("other-data");
  if (auto m = a.value("model-set")) o.model_set = *m;

  std::optional<runtime::tables> tables;
  if (o.end_to_end) {
    const std::string path = a.value("task").value_or("tasks/reaching.task");
    grammar::source_manager sources;
    grammar::diagnostic_sink sink;
    auto r = load_task(io, path, sources, sink);
    if (!r) return exit_input_errors;
    if (r->checked && !sink.has_errors()) {
      compiler::lower_options lo{path, sources.get(static_cast<std::uint32_t>(sources.size() - 1)).text()};
      tables = compiler::lower(*r->checked, lo, sink);
    }
    if (sink.has_errors() || !tables) {
      print_diagnostics(io, sources, sink, {});
      return exit_input_errors;
    }
    o.reaching_tables = &*tables;
  }
  if (auto e = eval::check_reaching_inputs(o)) {
    io.err << "maherp eval: " << *e << "\n";
    return exit_input_errors;
  }
  if (unknown_dynamics && o.end_to_end) {
    io.err << fmt::format("maherp eval: dynamics model '{}': use {}\n", *unknown_dynamics,
                          eval::dynamics_model_choices);
    return exit_input_errors;
  }
  progress_bar bar(io, !a.has("q"));
  o.progress = [&](const std::string& w, std::size_t d, std::size_t t) { bar(w, d, t); };
  auto e = eval::run_reaching_eval(o);
  bar.finish();
  if (e) {
    io.err << "maherp eval: " << *e << "\n";
    return exit_input_errors;
  }
  if (!a.has("q")) io.out << fmt::format("wrote {}/report.md, report.json and the figures\n", o.output.string());
  return exit_ok;
}

const registrar reg({"eval", "reproduce the paper's evaluation on the reaching data", &run_eval});

}  // namespace
}  // namespace maherp::cli
