// `maherp explain FILE [--composite NAME]`: per composite, the relations after closure, what
// closure implied, one witness scenario with sample times; as text, JSON or a witness chart.
#include <fmt/format.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "front_end.hpp"
#include "maherp/compiler/explain.hpp"
#include "maherp/runtime/atomic_file.hpp"
#ifdef MAHERP_HAVE_timeline
#include "maherp/timeline/witness.hpp"
#endif

namespace maherp::cli {
namespace {

namespace allen = compiler::allen;
using allen::relation;

constexpr const char* help = R"(usage: maherp explain FILE [--composite NAME] [--json] [--png OUT.png] [--width W]

For every composite of the task (or only NAME): the relation between each pair of slots after
path consistency, the relations that propagation implied beyond what was written, and one witness
scenario: a start and end sample for every slot that satisfies all constraints and durations.

  --composite NAME  explain only this composite
  --json            print JSON on stdout
  --png OUT.png     draw the witness scenario of the composite (needs --composite)
  --png-dir DIR     draw the witness scenario of every composite explained, as DIR/NAME.png
  --width W         width of the chart in pixels (default 1000)
  --werror, -q      as for 'maherp check'

Exit status: 0 success, 1 the task has errors, 2 bad usage or unreadable file.
)";

std::string cell(relation r) {
  if (r.is_universal()) return "any";
  if (r.is_empty()) return "none";
  return allen::to_string(r, allen::name_style::short_names);
}

std::string seconds_text(double s) { return fmt::format("{:.3f} s", s); }

nlohmann::ordered_json to_json(const compiler::explanation& x) {
  using ojson = nlohmann::ordered_json;
  ojson out = {{"task", x.task}, {"dt", x.dt}, {"composites", ojson::array()}};
  for (const auto& c : x.composites) {
    const std::size_t n = c.slots.size();
    ojson jc = {{"name", c.name}, {"level", c.level}, {"consistent", c.consistent}};
    jc["slots"] = ojson::array();
    for (const auto& s : c.slots) jc["slots"].push_back({{"name", s.name}, {"labels", s.labels}});
    jc["relations"] = ojson::array();
    jc["relation_names"] = ojson::array();
    for (std::size_t i = 0; i < n; ++i) {
      ojson row = ojson::array(), names = ojson::array();
      for (std::size_t j = 0; j < n; ++j) {
        row.push_back(c.relations.empty() ? 0 : c.at(i, j).bits());
        names.push_back(c.relations.empty() ? "" : allen::to_string(c.at(i, j)));
      }
      jc["relations"].push_back(row);
      jc["relation_names"].push_back(names);
    }
    jc["implied"] = ojson::array();
    for (const auto& im : c.implied) {
      jc["implied"].push_back({{"from", c.slots[im.from].name},
                               {"to", c.slots[im.to].name},
                               {"written", allen::to_string(im.written)},
                               {"closed", allen::to_string(im.closed)}});
    }
    jc["witness"] = ojson::array();
    for (const auto& w : c.witness) {
      jc["witness"].push_back(
          {{"slot", w.slot}, {"label", w.label}, {"start", w.start}, {"end", w.end}});
    }
    jc["hull"] = {{"min", c.hull_min}, {"max", c.hull_max ? ojson(*c.hull_max) : ojson(nullptr)}};
    out["composites"].push_back(jc);
  }
  return out;
}

void print_text(io& io, const compiler::explanation& x) {
  for (const auto& c : x.composites) {
    const std::size_t n = c.slots.size();
    io.out << fmt::format("composite {} (level {}, {} slot{}): {}\n", c.name, c.level, n, n == 1 ? "" : "s",
                          c.consistent ? "consistent" : "not decided");
    if (c.relations.empty()) continue;
    // The relation matrix, short names, one column per slot.
    std::size_t w = 3;
    for (std::size_t i = 0; i < n; ++i) {
      w = std::max(w, c.slots[i].name.size());
      for (std::size_t j = 0; j < n; ++j) w = std::max(w, cell(c.at(i, j)).size());
    }
    io.out << "  relations after propagation (row to column; < before, m meets, o overlaps, s starts, d during,\n"
              "  f finishes, = equals, > mi oi si di fi their converses):\n";
    io.out << "    " << std::string(w, ' ');
    for (std::size_t j = 0; j < n; ++j) io.out << "  " << fmt::format("{:<{}}", c.slots[j].name, w);
    io.out << "\n";
    for (std::size_t i = 0; i < n; ++i) {
      io.out << "    " << fmt::format("{:<{}}", c.slots[i].name, w);
      for (std::size_t j = 0; j < n; ++j)
        io.out << "  " << fmt::format("{:<{}}", i == j ? "=" : cell(c.at(i, j)), w);
      io.out << "\n";
    }
    if (c.implied.empty()) {
      io.out << "  implied by propagation: nothing beyond what is written\n";
    } else {
      io.out << "  implied by propagation:\n";
      for (const auto& im : c.implied)
        io.out << fmt::format("    {} {} {}   (written: {})\n", c.slots[im.from].name, allen::to_string(im.closed),
                              c.slots[im.to].name, allen::to_string(im.written));
    }
    io.out << fmt::format("  witness scenario (samples, dt = {} s):\n", x.dt);
    std::vector<std::string> ranges;
    std::size_t lw = 0, rw = 0;
    for (const auto& wi : c.witness) {
      ranges.push_back(fmt::format("[{}, {})", wi.start, wi.end));
      lw = std::max(lw, wi.label.size());
      rw = std::max(rw, ranges.back().size());
    }
    for (std::size_t i = 0; i < c.witness.size(); ++i) {
      const auto& wi = c.witness[i];
      io.out << fmt::format("    {:<{}}  {:<{}}  {:<{}}  {} .. {}\n", wi.slot, w, wi.label, lw,
                            ranges[i], rw, seconds_text(static_cast<double>(wi.start) * x.dt),
                            seconds_text(static_cast<double>(wi.end) * x.dt));
    }
    io.out << fmt::format(
        "  hull duration: {} .. {}\n", c.hull_min,
        c.hull_max ? fmt::format("{} samples", *c.hull_max) : std::string("unbounded"));
  }
}

int run_explain(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h")
      .flag("json")
      .flag("werror")
      .flag("quiet", "q")
      .option("composite")
      .option("png")
      .option("png-dir")
      .option("width");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (a.positional().size() != 1) throw usage_error{"give exactly one task file"};
  if (a.value("png") && !a.value("composite")) throw usage_error{"--png needs --composite NAME"};
  const int width = static_cast<int>(a.integer("width", 1, 100000).value_or(1000));
  grammar::source_manager sources;
  grammar::diagnostic_sink sink;
  const std::string& path = a.positional().front();
  auto r = load_task(io, path, sources, sink);
  if (!r) return exit_usage;
  diagnostics_options dopts{false, a.has("werror"), a.has("quiet")};
  if (a.has("json")) {
    if (dopts.werror) sink.promote_warnings();
  } else {
    print_diagnostics(io, sources, sink, dopts);
  }
  if (sink.has_errors() || !r->checked) {
    if (a.has("json")) print_diagnostics(io, sources, sink, {true, false, dopts.quiet});
    return exit_input_errors;
  }
  const auto explained =
      compiler::explain(*r->checked, sources.get(0), a.value("composite").value_or(""));
  if (!explained.value) {
    io.err << "maherp explain: " << explained.error << "\n";
    return exit_usage;
  }
  const compiler::explanation& x = *explained.value;
  if (a.has("json")) {
    io.out << to_json(x).dump(2) << "\n";
  } else {
    print_text(io, x);
  }

  std::vector<std::pair<const compiler::composite_explanation*, std::string>> charts;
  if (auto png = a.value("png")) charts.emplace_back(&x.composites.front(), *png);
  if (auto dir = a.value("png-dir")) {
    std::error_code ec;
    std::filesystem::create_directories(*dir, ec);
    if (ec) {
      io.err << "maherp explain: cannot create '" << *dir << "': " << ec.message() << "\n";
      return exit_usage;
    }
    for (const auto& c : x.composites)
      charts.emplace_back(&c, (std::filesystem::path(*dir) / (c.name + ".png")).string());
  }
  for (const auto& [c, png] : charts) {
#ifdef MAHERP_HAVE_timeline
    if (c->witness.empty()) continue;
    timeline::witness_scenario w;
    w.composite = c->name;
    w.dt = x.dt;
    for (const auto& wi : c->witness) w.slots.push_back({wi.slot, wi.label, wi.start, wi.end});
    for (const auto& wr : c->witness_relations) {
      w.relations.push_back(std::string(allen::long_name(wr.scenario)) +
                            (wr.allowed.is_basic()
                                 ? std::string()
                                 : " (allowed: " + allen::to_string(wr.allowed) + ")"));
    }
    timeline::witness_options wo;
    wo.width = width;
    auto bytes = timeline::render_witness(w, wo);
    if (!bytes) {
      io.err << "maherp explain: cannot draw the witness of '" << c->name << "': " << bytes.error()
             << "\n";
      return exit_input_errors;
    }
    if (auto err = runtime::write_file_atomically(png, *bytes)) {
      io.err << "maherp explain: " << *err << "\n";
      return exit_usage;
    }
#else
    (void)c;
    (void)png;
    (void)width;
    io.err << "maherp explain: this build has no timeline renderer; --png is not available\n";
    return exit_usage;
#endif
  }
  return exit_ok;
}

const registrar reg{{"explain", "relations after propagation and a witness scenario per composite", &run_explain}};

}  // namespace
}  // namespace maherp::cli
