// `maherp filter TABLES --evidence E.csv -o OUT.json`: run the recursive filter over an evidence
// file; write the recognised and predicted intervals and the filtered beliefs; score a truth.
#include <fmt/format.h>


#include "args.hpp"
#include "commands.hpp"
#include "maherp/eval/segmentation.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/evidence.hpp"
#include "maherp/runtime/recognition_file.hpp"
#include "maherp/runtime/intervals.hpp"
#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help =
    R"help(usage: maherp filter TABLES --evidence E.csv -o OUT.json [options]

Runs the recursive filter of docs/filter.md over per-sample evidence (maherp.evidence, CSV)
and writes an intervals file (maherp.intervals, version 2) with the tracks `inferred` (the MAP
segmentation of every level over all samples) and `predicted` (the most probable intervals
after the last sample), and the filtered beliefs of track `inferred`: one block per stream
(its labels and "(ended)") and one per level >= 1 (its composites and "(none)"). Says which
mode ran (exact or factorised) and why.

  --evidence FILE      the evidence (required)
  -o, --output FILE    where to write the intervals (required; written atomically)
  --truth FILE         an intervals file with the true timeline (e.g. from `maherp sample`): its
                       first track is copied into the output as `truth`, and frame accuracy,
                       segmental edit score and F1@{10,25,50} are printed per level
  --lag N              fixed lag, in samples, of the on-line recognition (filter_options::lag,
                       default 0): with N > 0 a track `fixed-lag` holds every sample's label as
                       recognised N samples later (the MAP label at u given the evidence up to
                       u + N; the last N samples have none), each run's confidence the mean over
                       its samples of P(its label at u | evidence up to u + N) (fixed-lag
                       smoothing, a backward pass of N samples after each sample);
                       `inferred` stays the MAP over all samples
  --smooth             beliefs of the streams smoothed over all samples (forward-backward)
                       instead of filtered
  --horizon T          how far `predicted` reaches, with a unit: 2s, 500ms, 100samples
                       (default 1s)
  --mode MODE          exact, factorised or auto (default auto: exact when the product state
                       is small enough)
  --composite-samples N
                       posterior samples per step for composite beliefs that have no exact
                       form (default 200; 0 leaves those belief strips out, which is much
                       faster)
  -q                   print nothing but errors

Exit status: 0 written, 1 the tables, evidence or truth have errors (each printed with its
location; nothing written), 2 bad usage or a file cannot be read or written.
)help";

std::string percent(double x) { return fmt::format("{:.1f}", 100.0 * x); }

int run_filter(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h")
      .flag("quiet", "q")
      .flag("smooth")
      .option("evidence")
      .output_option()
      .option("truth")
      .option("lag")
      .option("horizon")
      .option("mode")
      .option("composite-samples");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (a.positional().size() != 1) throw usage_error{"filter takes exactly one tables file"};
  auto evidence_path = a.value("evidence");
  auto output = a.output();
  if (!evidence_path || evidence_path->empty())
    throw usage_error{"filter needs --evidence E.csv"};
  if (!output || output->empty()) throw usage_error{"filter needs an output file: -o OUT.json"};
  runtime::filter_options opts;
  if (auto m = a.value("mode")) {
    const auto mode = runtime::parse_filter_mode(*m);
    if (!mode)
      throw usage_error{fmt::format("--mode '{}': use {}", *m, runtime::filter_mode_choices)};
    opts.mode = *mode;
  }
  opts.lag = static_cast<int>(a.integer("lag", 0, 1'000'000'000).value_or(0));
  opts.composite_samples = static_cast<int>(
      a.integer("composite-samples", 0, 1'000'000'000).value_or(opts.composite_samples));

  const std::string& path = a.positional().front();
  auto loaded = runtime::load_tables_file(path);
  if (!loaded) return report_problems(io, path, loaded);
  const runtime::tables& t = *loaded.value;
  std::int64_t horizon = 0;
  {
    auto h = runtime::parse_sample_duration(a.value("horizon").value_or("1s"), t.dt);
    if (!h) throw usage_error{"--horizon: " + h.error()};
    horizon = *h;
  }

  auto ev = runtime::read_evidence_file(*evidence_path, t);
  if (!ev) return report_problems(io, *evidence_path, ev);
  std::optional<runtime::track> truth;
  if (auto truth_path = a.value("truth")) {
    auto r = runtime::read_intervals_file(*truth_path);
    if (!r) return report_problems(io, *truth_path, r);
    if (r->tracks.empty()) {
      io.err << fmt::format("maherp: {}: the truth has no track\n", *truth_path);
      return exit_input_errors;
    }
    truth = r->tracks.front();
    truth->name = "truth";
  }

  runtime::recognition_options run;
  run.filter = opts;
  run.horizon = horizon;
  run.smooth = a.has("smooth");
  auto result = runtime::run_recognition(t, *ev, run);
  if (truth) result.file.tracks.insert(result.file.tracks.begin(), *truth);
  auto problems = runtime::validate_intervals(result.file);
  if (!problems.empty()) {
    throw std::logic_error(fmt::format("the filter's intervals do not validate: at {}: {}",
                                       problems.front().location, problems.front().reason));
  }
  if (auto err = runtime::write_file_atomically(
          *output, runtime::write_recognition(t, result.file, result.contradiction_notes))) {
    io.err << "maherp: " << *err << "\n";
    return exit_usage;
  }
  if (a.has("quiet")) return exit_ok;
  const std::int64_t samples = ev->samples();
  io.out << fmt::format("{}: {} samples filtered in {} mode\n", *evidence_path, samples,
                        runtime::filter_mode_name(result.mode));
  for (const auto& n : result.notes) io.out << "  note: " << n << "\n";
  for (std::size_t k = 0; k < result.contradictions.size() && k < 10; ++k)
    io.out << fmt::format("  the evidence contradicts the model at sample {}: restarted from the "
                          "prior (noted in the output's x-contradictions)\n",
                          result.contradictions[k]);
  if (result.contradictions.size() > 10)
    io.out << fmt::format("  ... {} contradictions in all\n", result.contradictions.size());
  io.out << fmt::format("  log p(X) = {:.6g}\n", result.log_evidence);
  io.out << fmt::format("wrote {} (inferred: {} intervals, predicted: {} over {} samples{})\n",
                        *output, result.inferred_count, result.predicted_count, horizon,
                        result.fixed_lag_count > 0
                            ? fmt::format(", fixed-lag: {} intervals at lag {}",
                                          result.fixed_lag_count, opts.lag)
                            : std::string());
  if (truth) {
    io.out << "scores against the truth (percent):\n";
    io.out << "  level  frame-acc  edit   F1@10  F1@25  F1@50  truth  inferred\n";
    for (const auto& s : eval::score_tracks(*truth, result.file.tracks[truth ? 1 : 0], samples)) {
      io.out << fmt::format("  {:>5}  {:>9}  {:>5}  {:>5}  {:>5}  {:>5}  {:>5}  {:>8}\n", s.level,
                            percent(s.frame_accuracy), percent(s.edit), percent(s.f1_10),
                            percent(s.f1_25), percent(s.f1_50), s.truth_segments,
                            s.predicted_segments);
    }
  }
  return exit_ok;
}

const registrar reg{{"filter", "run the recursive filter over per-sample evidence", &run_filter}};

}  // namespace
}  // namespace maherp::cli
