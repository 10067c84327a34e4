// `maherp simulate`: generates the reaching data sets (sim/) and the preview picture.
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "args.hpp"
#include "commands.hpp"
#include "progress_bar.hpp"
#include "maherp/sim/dataset_writer.hpp"
#include "maherp/sim/generator.hpp"
#include "maherp/sim/preview.hpp"

namespace maherp::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* help_text = R"(usage: maherp simulate -o DIR [options]
       maherp simulate --preview OUT.png [--preview-label LABEL]

Generates the reaching data sets (docs/simulation.md, docs/datasets.md): optimal reaches of a
muscle-driven three-joint arm from pose I into the target volumes A, B, C and between them.

options:
  -o, --output DIR     write the data set directory DIR (must not exist, or be empty);
                       --out DIR is the same
  --labels L1,L2,...   labels to write (default: all nine: I_to_A,I_to_B,I_to_C,A_to_B,A_to_C,
                       B_to_A,B_to_C,C_to_A,C_to_B); reaches they start from are solved as needed
  --per-label N        trajectories per label, 1..1000 (default 1000)
  --noise P1,P2,...    noise levels in percent of each joint's range of motion (default 0,10,30,50)
  --targets T          grid (default: the paper's 5 mm grid in each cube) or uniform (one
                       uniform point inside each grid cell used, off the grid, seeded by --seed)
  --seed S             seed of the noise, the train/test split and uniform targets (default 1)
  --threads K          worker threads (default 1); results do not depend on K
  --csv                also write csv/<data set>/<label>.csv
  --centre-a X,Y,Z     centre of volume A in metres (default 0.20,-0.30,0.15); likewise
  --centre-b X,Y,Z     --centre-b (0.40,-0.10,0.20) and --centre-c (0.15,0.05,0.10)
  --centre-c X,Y,Z
  --preview OUT.png    draw one reach (to the centre of its volume) at three poses
  --preview-label L    the reach to draw (default I_to_B)
  -q                   print errors only
)";

// The exit status of a simulator error: bad options are bad usage; an unreachable target or a
// reach that failed is a problem of the input (the arm, the volumes).
int exit_status_of(const sim::sim_error& e) {
  return e.kind == sim::sim_error_kind::bad_options ? exit_usage : exit_input_errors;
}

// Checks that DIR can be created: its parent is a writable directory and DIR is absent or empty.
std::optional<std::string> check_output(const fs::path& out) {
  std::error_code ec;
  fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec)))
    return fmt::format("'{}' already exists and is not an empty directory", out.string());
  if (!fs::is_directory(parent, ec)) return fmt::format("'{}' is not a directory", parent.string());
  if (::access(parent.c_str(), W_OK) != 0)
    return fmt::format("cannot write in '{}': permission denied", parent.string());
  return std::nullopt;
}

int run_preview(const std::string& out, const std::string& label_name, const sim::generation_options& gen,
                const sim::arm_model& arm, io& io, bool quiet) {
  auto reach = sim::solve_label_reach(arm, gen, label_name);
  if (!reach.value) {
    if (reach.error->kind == sim::sim_error_kind::bad_options)
      throw usage_error{reach.error->message};
    io.err << "maherp simulate: " << reach.error->message << "\n";
    return exit_status_of(*reach.error);
  }
  const auto& s = reach.value->solution;
  const auto label = sim::parse_label(label_name);
  std::string title = fmt::format("{}: optimal reach to the centre of {} (final error {:.2f} mm)", label_name,
                                  label->to, s.final_error * 1e3);
  if (auto e = sim::render_preview(arm, s, reach.value->target, gen.volumes, title, out)) {
    io.err << "maherp simulate: " << *e << "\n";
    return exit_usage;
  }
  if (!quiet) io.out << fmt::format("wrote {}\n", out);
  return exit_ok;
}

int run_simulate(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("csv").flag("q", "q");
  a.output_option().alias("out", "output");
  a.option("labels").option("targets").option("per-label").option("noise").option("seed").option("threads");
  a.option("centre-a").option("centre-b").option("centre-c").option("preview").option("preview-label");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help_text;
    return exit_ok;
  }
  if (!a.positional().empty()) throw usage_error{fmt::format("unexpected argument '{}'", a.positional()[0])};
  const bool quiet = a.has("q");
  sim::arm_model arm;
  sim::generation_options gen;
  if (auto v = a.list("labels")) gen.labels = std::move(*v);
  if (auto n = a.integer("per-label", 1, 1000000)) gen.per_label = static_cast<int>(*n);
  if (auto n = a.integer("threads", 1, 1024)) gen.threads = static_cast<int>(*n);
  const char* names[3] = {"centre-a", "centre-b", "centre-c"};
  for (int i = 0; i < 3; ++i) {
    if (auto p = a.number_list(names[i], 3))
      gen.volumes[i].centre = sim::vec3((*p)[0], (*p)[1], (*p)[2]);
  }
  sim::write_options wo;
  if (auto levels = a.integer_list("noise", 0, 100)) {
    wo.noise.clear();
    for (auto p : *levels) {
      if (std::find(wo.noise.begin(), wo.noise.end(), static_cast<int>(p)) != wo.noise.end())
        throw usage_error{fmt::format("--noise: level {} is given twice", p)};
      wo.noise.push_back(static_cast<int>(p));
    }
  }
  if (auto seed = a.unsigned_integer("seed")) wo.seed = *seed;
  gen.target_seed = wo.seed;
  if (auto t = a.value("targets")) {
    if (*t == "uniform")
      gen.targets = sim::target_placement::uniform;
    else if (*t != "grid")
      throw usage_error{fmt::format("--targets: must be grid or uniform, not '{}'", *t)};
  }
  wo.csv = a.has("csv");

  auto out = a.output();
  auto preview = a.value("preview");
  if (!out && !preview) throw usage_error{"give -o DIR (or --preview OUT.png)"};
  if (preview) {
    int rc = run_preview(*preview, a.value("preview-label").value_or("I_to_B"), gen, arm, io, quiet);
    if (rc != exit_ok || !out) return rc;
  }
  if (auto e = sim::validate(arm, gen)) {
    io.err << "maherp simulate: " << e->message << "\n";
    return exit_status_of(*e);
  }
  if (auto e = check_output(*out)) {
    io.err << "maherp simulate: " << *e << "\n";
    return exit_usage;
  }
  progress_bar bar(io, !quiet);
  gen.progress = [&](std::size_t done, std::size_t total) { bar("reaches", done, total); };
  sim::generation_result result = sim::generate(arm, gen);
  bar.finish();
  if (result.failed > 0) {
    io.err << fmt::format("maherp simulate: {} of {} reaches failed; no data set was written:\n", result.failed,
                          result.solved);
    std::size_t shown = 0;
    for (const auto& f : result.failures) {
      if (++shown > 20) {
        io.err << fmt::format("  ... and {} more\n", result.failures.size() - 20);
        break;
      }
      io.err << "  " << f << "\n";
    }
    return exit_input_errors;
  }
  if (auto e = sim::write_dataset(*out, arm, gen, result, wo)) {
    io.err << "maherp simulate: " << *e << "\n";
    return exit_usage;
  }
  if (!quiet) {
    std::vector<std::string> sets;
    std::vector<int> levels = wo.noise;
    if (std::find(levels.begin(), levels.end(), 0) == levels.end()) levels.insert(levels.begin(), 0);
    for (const auto& d : sim::dataset_definitions(levels)) sets.push_back(d.first);
    io.out << fmt::format("simulated {} reaches ({} labels x {}, {} prerequisite) in {:.1f} s with {} thread{}\n",
                          result.solved, gen.labels.size(), gen.per_label,
                          result.solved - gen.labels.size() * static_cast<std::size_t>(gen.per_label),
                          result.seconds, gen.threads, gen.threads == 1 ? "" : "s");
    io.out << fmt::format("failures: 0, retried: {}, worst final error: {:.3f} mm ({})\n", result.retried,
                          result.worst_error * 1e3, result.worst);
    io.out << fmt::format("wrote {} to {}\n", fmt::join(sets, ", "), out->c_str());
  }
  return exit_ok;
}

const registrar reg({"simulate", "generate the reaching data sets (arm model + optimal control)", &run_simulate});

}  // namespace
}  // namespace maherp::cli
