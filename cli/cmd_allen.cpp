// `maherp allen`: decides Allen networks in the plain CSP format, or generates model A networks.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "maherp/compiler/allen/csp.hpp"
#include "maherp/compiler/allen/generator.hpp"
#include "maherp/compiler/allen/solver.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/read_file.hpp"

namespace maherp::cli {
namespace {

namespace allen = maherp::compiler::allen;

constexpr std::string_view usage =
    R"(usage: maherp allen FILE.csp [--pc-only] [--json] [--scenario] [--max-nodes N]
                    [--time-limit S] [--restarts B] [--lookahead K] [--lookahead-after F]
                    [--kernel NAME]
       maherp allen --generate --nodes N --degree D [--size S] [--seed K] [--count C] [-o PATH]

Decides each Allen network of FILE.csp (the plain CSP format; several networks per file are
allowed). For each network the first line printed is `consistent` or `inconsistent`, then
statistics. Exit status 0 when every network was decided, 1 for a malformed file, 2 when the
file cannot be read.

  --pc-only      stop after path consistency: `consistent` then only means that closure found
                 no empty relation (which does not prove consistency)
  --json         print {"file": ..., "networks": [...]} instead of text
  --scenario     also print a witness atomic scenario of each consistent network, in CSP format
  --max-nodes N  give up (verdict `unknown`) after N search nodes per network (default: no limit)
  --time-limit S give up (verdict `unknown`) after S seconds of search per network (default: none)
  --restarts B   restart the search from the root after B, B, 2B, B, B, 2B, 4B, ... failed
                 branches (Luby's sequence), keeping what it learnt about conflicting pairs;
                 still complete (default: no restarts)
  --lookahead K  at every search node, try both branches of the K best candidate pairs first
                 and branch on the one that refines most; a failing branch fixes the other
                 (default 16; 0 turns it off)
  --lookahead-after F
                 start the look-ahead, restarting from the root, once F branches have failed
                 (default 1: networks decided without a failed branch never pay for it; 0: from
                 the root)
  --kernel NAME  the closure's inner loop: portable, avx2 or avx512 (default: the fastest this
                 processor runs); all give the same search, at different speeds

  --generate     write random networks of Nebel's model A(n, d, s) in CSP format instead:
    --nodes N    n nodes (at most 2000)
    --degree D   n*D/2 constrained pairs, chosen at random
    --size S     average relation size (default 6.5): one random basic relation plus each
                 other basic relation with probability (S-1)/12
    --seed K     seed of the first network (default 1); network k uses seed K+k
    --count C    number of networks (default 1)
    -o, --output PATH
                 output file (count 1) or directory (count > 1, files A-nN-dD-sS-seedK.csp);
                 without it the networks are printed one after the other
)";

std::string format_ms(double seconds) {
  return fmt::format("{:.3f} ms", seconds * 1e3);
}

int run_generate(const args& a, io& io) {
  if (!a.value("nodes") || !a.value("degree"))
    throw usage_error{"--generate needs --nodes and --degree"};
  const auto nodes = *a.integer("nodes", 1, allen::max_nodes);
  // (a degree of n - 1 or more constrains every pair)
  const double degree = *a.number("degree", 0, 1e6);
  const double size = a.number("size", 1, 13).value_or(6.5);
  const auto seed =
      static_cast<std::uint64_t>(a.integer("seed", 0, 1'000'000'000'000'000).value_or(1));
  const auto count = a.integer("count", 1, 100000).value_or(1);
  const auto output = a.output();
  const int total = static_cast<int>(count);
  if (output && total > 1) std::filesystem::create_directories(*output);
  for (int k = 0; k < total; ++k) {
    const allen::model_a model{static_cast<int>(nodes), degree, size,
                               seed + static_cast<std::uint64_t>(k)};
    const std::string text = allen::write_csp(allen::generate(model), allen::describe(model));
    if (!output) {
      io.out << text;
      continue;
    }
    std::filesystem::path path = *output;
    if (total > 1)
      path /= fmt::format("A-n{}-d{}-s{}-seed{}.csp", model.nodes, model.degree, model.label_size,
                          model.seed);
    if (auto err = runtime::write_file_atomically(path, text)) {
      io.err << "maherp allen: cannot write " << path.string() << ": " << *err << "\n";
      return exit_usage;
    }
  }
  return exit_ok;
}

std::string verdict_name(allen::verdict v) {
  switch (v) {
    case allen::verdict::consistent:
      return "consistent";
    case allen::verdict::inconsistent:
      return "inconsistent";
    case allen::verdict::unknown:
      return "unknown";
  }
  return "unknown";
}

int run_allen(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("pc-only").flag("json").flag("scenario").flag("generate");
  a.option("max-nodes")
      .option("time-limit")
      .option("restarts")
      .option("lookahead")
      .option("kernel")
      .option("lookahead-after")
      .option("nodes")
      .option("degree")
      .option("size")
      .option("seed")
      .option("count")
      .output_option();
  a.parse(argv);
  if (a.has("help")) {
    io.out << usage;
    return exit_ok;
  }
  if (a.has("generate")) {
    if (!a.positional().empty()) throw usage_error{"--generate takes no input file"};
    return run_generate(a, io);
  }
  if (a.positional().size() != 1) throw usage_error{"expected exactly one FILE.csp"};
  const std::string file = a.positional()[0];
  constexpr std::int64_t quadrillion = 1'000'000'000'000'000;
  const auto max_nodes =
      static_cast<std::uint64_t>(a.integer("max-nodes", 0, 1'000'000'000'000'000'000).value_or(0));
  const double time_limit = a.number("time-limit", 0, 1e9).value_or(0);
  const auto lookahead = static_cast<std::uint64_t>(
      a.integer("lookahead", 0, 100000).value_or(allen::search_options{}.lookahead));
  const auto lookahead_after = static_cast<std::uint64_t>(
      a.integer("lookahead-after", 0, quadrillion)
          .value_or(static_cast<std::int64_t>(allen::search_options{}.lookahead_after)));
  const auto restarts =
      static_cast<std::uint64_t>(a.integer("restarts", 0, quadrillion).value_or(0));

  allen::closure_kernel kernel = allen::path_consistency::best_kernel();
  if (const auto name = a.value("kernel")) {
    const auto k = allen::kernel_from_name(*name);
    if (!k) throw usage_error{"--kernel must be portable, avx2 or avx512"};
    if (!allen::path_consistency::kernel_available(*k))
      throw usage_error{
          fmt::format("this processor does not run the {} kernel", allen::kernel_name(*k))};
    kernel = *k;
  }

  const auto text = runtime::read_file(file);
  if (!text) {
    io.err << "maherp allen: " << text.error() << "\n";
    return exit_usage;
  }
  const auto parsed = allen::parse_csp(*text);
  if (!parsed.ok()) {
    for (const auto& e : parsed.errors)
      io.err << file << ":" << e.line << ": error: " << e.message << "\n";
    return exit_input_errors;
  }

  nlohmann::json networks = nlohmann::json::array();
  for (std::size_t k = 0; k < parsed.networks.size(); ++k) {
    const auto& csp = parsed.networks[k];
    const auto t0 = std::chrono::steady_clock::now();
    allen::solve_result r;
    if (a.has("pc-only")) {
      r = allen::close_only(csp.net, kernel);
    } else {
      allen::search_options o;
      o.want_scenario = a.has("scenario");
      o.node_limit = max_nodes;
      o.restart_base = restarts;
      o.time_limit_seconds = time_limit;
      o.lookahead = static_cast<int>(lookahead);
      o.lookahead_after = lookahead_after;
      o.kernel = kernel;
      r = allen::solve(csp.net, o);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t edges = csp.net.constrained_pairs();
    if (a.has("json")) {
      nlohmann::json j = {{"name", csp.name},
                          {"line", csp.line},
                          {"verdict", verdict_name(r.result)},
                          {"pc_only", a.has("pc-only")},
                          {"nodes", csp.net.size()},
                          {"constrained_pairs", edges},
                          {"closure_kernel", allen::kernel_name(kernel)},
                          {"closure_ms", r.stats.closure_seconds * 1e3},
                          {"closure_revisions", r.root.revisions},
                          {"search_nodes", r.stats.nodes},
                          {"backtracks", r.stats.backtracks},
                          {"restarts", r.stats.restarts},
                          {"lookahead_probes", r.stats.probes},
                          {"lookahead_forced", r.stats.forced},
                          {"revisions", r.stats.revisions},
                          {"time_ms", seconds * 1e3}};
      if (!r.root.consistent)
        j["empty_relation"] = {
            {"from", r.root.empty.from}, {"to", r.root.empty.to}, {"via", r.root.via}};
      if (r.result == allen::verdict::consistent && r.scenario.size() > 0) {
        nlohmann::json s = nlohmann::json::array();
        for (int i = 0; i < r.scenario.size(); ++i)
          for (int jj = i + 1; jj < r.scenario.size(); ++jj)
            s.push_back(
                {i, jj, allen::to_string(r.scenario.at(i, jj), allen::name_style::short_names)});
        j["scenario"] = s;
      }
      networks.push_back(j);
      continue;
    }
    io.out << verdict_name(r.result) << "\n";
    if (parsed.networks.size() > 1)
      io.out << fmt::format("network: {} of {}, line {}{}\n", k + 1, parsed.networks.size(),
                            csp.line, csp.name.empty() ? "" : " (" + csp.name + ")");
    else if (!csp.name.empty())
      io.out << "network: " << csp.name << "\n";
    io.out << "nodes: " << csp.net.size() << "\n";
    io.out << "constrained pairs: " << edges << "\n";
    io.out << "closure (" << allen::kernel_name(kernel)
           << "): " << format_ms(r.stats.closure_seconds) << ", " << r.root.revisions
           << " revisions";
    if (!r.root.consistent) {
      if (r.root.via >= 0)
        io.out << fmt::format(", empty relation from {} to {} (via {})", r.root.empty.from,
                              r.root.empty.to, r.root.via);
      else
        io.out << fmt::format(", empty relation from {} to {} as written", r.root.empty.from,
                              r.root.empty.to);
    }
    io.out << "\n";
    if (a.has("pc-only")) {
      io.out << "search: skipped (--pc-only)\n";
    } else if (r.root.consistent) {
      io.out << "search: " << r.stats.nodes << " nodes, " << r.stats.backtracks << " backtracks, "
             << (r.stats.restarts ? fmt::format("{} restarts, ", r.stats.restarts) : "")
             << (r.stats.probes ? fmt::format("{} look-ahead probes ({} forced), ", r.stats.probes,
                                              r.stats.forced)
                                : "")
             << r.stats.revisions << " revisions, " << format_ms(r.stats.search_seconds) << "\n";
    } else {
      io.out << "search: not needed\n";
    }
    io.out << "time: " << format_ms(seconds) << "\n";
    if (a.has("scenario") && r.result == allen::verdict::consistent && r.scenario.size() > 0)
      io.out << allen::write_csp(r.scenario, "scenario of " + (csp.name.empty() ? file : csp.name));
  }
  if (a.has("json"))
    io.out << nlohmann::json{{"file", file}, {"networks", networks}}.dump(2) << "\n";
  return exit_ok;
}

const registrar reg{
    {"allen", "decide Allen networks in the plain CSP format (or generate them)", &run_allen}};

}  // namespace
}  // namespace maherp::cli
