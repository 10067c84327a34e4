// `maherp sample TABLES.json --seed N --duration T -o INTERVALS.json [--evidence E.csv]`: draw a
// timeline from the model's prior, and optionally synthetic evidence next to it.
#include <fmt/format.h>

#include "args.hpp"
#include "commands.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/evidence.hpp"
#include "maherp/runtime/intervals.hpp"
#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help =
    R"(usage: maherp sample TABLES.json --seed N --duration T -o INTERVALS.json
                     [--evidence E.csv [--evidence-noise margin=M,sd=S]]

Draws one timeline from the prior of the model (docs/filter.md): the level-0 segments of all
streams jointly, sample by sample, from the semi-Markov chains reweighted by the Allen
plausibility of every pair of segments that intersect or meet (hard rules are never broken; a
draw that reaches a dead end is redrawn, at most 1000 times); the segments open at T are
kept whole. Then the composite instances of every level that the segments form. Writes the
intervals file (maherp.intervals, version 1). The same tables and seed give the same bytes.

  --seed N           the random seed, 0 .. 2^64 - 1 (required)
  --duration T       how long to sample, with a unit: 30s, 500ms, 100samples (required)
  -o, --output FILE  where to write the intervals (required)
  --evidence FILE    also write synthetic evidence (maherp.evidence) for samples 0 .. T-1 of
                     the drawn timeline: per sample and stream, the true label (or `end` once
                     the stream has ended) scores 0, every other label -M, each plus S times a
                     standard normal draw; written relative to `end` (docs/filter.md)
  --evidence-noise margin=M,sd=S
                     the noise model (default margin=2,sd=1); M, S finite and >= 0
  -q                 print nothing on success

Exit status: 0 written, 1 the tables are invalid or have no timeline of T samples, 2 bad usage or a file cannot be read or written.
)";

int run_sample(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("quiet", "q").option("seed").option("duration").output_option()
      .option("evidence").option("evidence-noise");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (a.positional().size() != 1) throw usage_error{"sample takes exactly one tables file"};
  auto duration_text = a.value("duration");
  auto output = a.output();
  if (!a.value("seed")) throw usage_error{"sample needs --seed N"};
  if (!duration_text) throw usage_error{"sample needs --duration T, e.g. --duration 30s"};
  if (!output || output->empty())
    throw usage_error{"sample needs an output file: -o INTERVALS.json"};
  auto evidence_path = a.value("evidence");
  auto noise_text = a.value("evidence-noise");
  if (evidence_path && evidence_path->empty()) throw usage_error{"--evidence needs a file name"};
  if (noise_text && !evidence_path)
    throw usage_error{"--evidence-noise needs --evidence E.csv (where to write the evidence)"};
  runtime::evidence_noise noise;
  if (noise_text) {
    auto n = runtime::parse_evidence_noise(*noise_text);
    if (!n) throw usage_error{"--evidence-noise: " + n.error()};
    noise = *n;
  }
  const std::uint64_t seed = *a.unsigned_integer("seed");
  const std::string& path = a.positional().front();
  auto loaded = runtime::load_tables_file(path);
  if (!loaded) return report_problems(io, path, loaded);
  auto duration = runtime::parse_sample_duration(*duration_text, loaded.value->dt);
  if (!duration) throw usage_error{"--duration: " + duration.error()};

  runtime::sample_options opts;
  opts.seed = seed;
  opts.duration = *duration;
  auto result = runtime::sample_timeline(*loaded.value, opts);
  if (!result.failure.empty()) {
    io.err << fmt::format("maherp: {}: cannot sample {} samples: {}\n", path, *duration,
                          result.failure);
    return exit_input_errors;
  }
  auto file = runtime::to_intervals_file(*loaded.value, result);
  auto problems = runtime::validate_intervals(file);
  if (!problems.empty()) {
    throw std::logic_error(fmt::format("the sampled intervals do not validate: at {}: {}",
                                       problems.front().location, problems.front().reason));
  }
  if (auto err = runtime::write_file_atomically(*output, runtime::write_intervals(file))) {
    io.err << "maherp: " << *err << "\n";
    return exit_usage;
  }
  if (evidence_path) {
    const auto e = runtime::synthetic_evidence(*loaded.value, result, *duration, noise, seed);
    const std::string text = runtime::write_evidence(*loaded.value, e);
    if (auto err = runtime::write_file_atomically(*evidence_path, text)) {
      io.err << "maherp: " << *err << "\n";
      return exit_usage;
    }
  }
  if (!a.has("quiet")) {
    std::size_t composites = 0;
    for (const auto& x : result.intervals) composites += x.level > 0 ? 1 : 0;
    io.out << fmt::format("{}: wrote {} ({} segments, {} composite instances over {} samples",
                          path, *output, result.intervals.size() - composites, composites,
                          *duration);
    if (result.rejections > 0)
      io.out << fmt::format("; {} draws redrawn after a dead end", result.rejections);
    io.out << ")\n";
    if (evidence_path)
      io.out << fmt::format("{}: wrote {} (synthetic evidence, margin={} sd={}, {} samples)\n",
                            path, *evidence_path, noise.margin, noise.sd, *duration);
  }
  return exit_ok;
}

const registrar reg{{"sample", "draw interval sequences from compiled tables", &run_sample}};

}  // namespace
}  // namespace maherp::cli
