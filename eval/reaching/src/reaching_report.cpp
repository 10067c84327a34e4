// report.md of the reaching evaluation: the paper's tables with our value beside the paper's in
// every cell (the paper's numbers: Experimental Evaluation of the MA-HERP paper).
#include <map>

#include <fmt/format.h>

#include "reaching_detail.hpp"

namespace maherp::eval::detail {
namespace {

struct paper_forecast {
  double pcc[3], pcc_sd[3], rmse[3], rmse_sd[3], time, time_sd;
};

// Table 1 and the forecast-time table of the paper, per data set and label.
const std::map<std::string, std::map<std::string, paper_forecast>>& paper_forecasts() {
  static const std::map<std::string, std::map<std::string, paper_forecast>> t = {
      {"D-0",
       {{"I_to_A", {{.99, .99, .99}, {.01, .02, .06}, {.01, .01, .01}, {.01, .01, .01}, .1363, .0130}},
        {"I_to_B", {{.98, .86, .21}, {.06, .32, .78}, {.02, .01, .01}, {.01, .01, .01}, .1457, .0013}},
        {"I_to_C", {{.99, .99, .99}, {.01, .01, .33}, {.01, .01, .01}, {.01, .01, .01}, .1448, .0017}},
        {"A_to_B", {{.99, .98, .62}, {.01, .05, .60}, {.01, .01, .01}, {.01, .01, .01}, .1359, .0131}},
        {"A_to_C", {{.99, .99, .99}, {.01, .01, .02}, {.01, .02, .01}, {.01, .01, .01}, .1382, .0133}},
        {"B_to_A", {{.99, .94, .96}, {.02, .17, .14}, {.01, .02, .01}, {.01, .02, .01}, .1462, .0019}},
        {"B_to_C", {{.85, .99, .95}, {.24, .04, .12}, {.02, .04, .01}, {.01, .02, .01}, .1385, .0132}},
        {"C_to_A", {{.99, .96, .89}, {.04, .08, .27}, {.01, .02, .01}, {.01, .02, .01}, .1473, .0034}},
        {"C_to_B", {{.99, .93, .69}, {.03, .11, .41}, {.01, .02, .01}, {.01, .02, .01}, .1384, .0125}}}},
      {"D-0-10-30",
       {{"I_to_A", {{.37, .48, .36}, {.40, .40, .21}, {.25, .29, .25}, {.21, .25, .21}, .1753, .0097}},
        {"I_to_B", {{.51, .15, .14}, {.37, .32, .28}, {.28, .28, .23}, {.25, .25, .20}, .1783, .0027}},
        {"I_to_C", {{.55, .79, .35}, {.38, .24, .39}, {.20, .29, .24}, {.17, .24, .20}, .1777, .0019}},
        {"A_to_B", {{.55, .28, .23}, {.37, .37, .35}, {.27, .28, .24}, {.24, .25, .20}, .1452, .0080}},
        {"A_to_C", {{.56, .80, .38}, {.39, .23, .40}, {.20, .29, .25}, {.17, .24, .20}, .1433, .0082}},
        {"B_to_A", {{.43, .42, .36}, {.41, .41, .42}, {.25, .29, .25}, {.21, .25, .21}, .1462, .0025}},
        {"B_to_C", {{.44, .73, .32}, {.41, .29, .37}, {.20, .31, .25}, {.17, .24, .20}, .1427, .0089}},
        {"C_to_A", {{.42, .46, .15}, {.39, .38, .32}, {.26, .30, .24}, {.22, .25, .20}, .1460, .0018}},
        {"C_to_B", {{.62, .31, .14}, {.33, .37, .30}, {.27, .29, .24}, {.23, .25, .20}, .1420, .0084}}}}};
  return t;
}

// Paper: sliding-window accuracy, best prefix length, classification time.
struct paper_classify {
  double accuracy;
  int best_prefix;
  double time, time_sd;
};
const std::map<std::string, std::map<std::string, paper_classify>>& paper_classifiers() {
  static const std::map<std::string, std::map<std::string, paper_classify>> t = {
      {"D-0",
       {{"I_to_ABC", {0.95, 170, .0007, .0003}},
        {"A_to_BC", {1.00, 30, .0006, .0}},
        {"B_to_AC", {0.89, 250, .0006, .0}},
        {"C_to_AB", {0.61, 220, .0006, .0}}}},
      {"D-0-10-30",
       {{"I_to_ABC", {0.66, 230, .0006, .0}},
        {"A_to_BC", {1.00, 130, .0006, .0}},
        {"B_to_AC", {0.50, 0, .0006, .0}},
        {"C_to_AB", {0.80, 240, .0006, .0}}}}};
  return t;
}

std::string triple(const json& v, int digits) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v[0].get<double>(), digits, v[1].get<double>(),
                     digits, v[2].get<double>(), digits);
}
std::string triple(const double* v) { return fmt::format("({:.2f}, {:.2f}, {:.2f})", v[0], v[1], v[2]); }

std::string arrow(const std::string& label) {
  // "I_to_A" -> "I→A"
  return label.size() >= 6 ? label.substr(0, label.find("_to_")) + "→" + label.substr(label.find("_to_") + 4) : label;
}

void forecast_section(std::string& md, const json& fc, bool with_paper) {
  for (const auto& [set, labels] : fc.items()) {
    const auto pit = paper_forecasts().find(set);
    md += fmt::format("\n### {} (ours / paper)\n\n", set);
    md += "| Model | forecaster | PCC (Avg.) | PCC (Std.) | RMSE (Avg.) [rad] | RMSE (Std.) [rad] | PCC undefined |\n";
    md += "|---|---|---|---|---|---|---|\n";
    for (const auto& [label, rows] : labels.items()) {
      const paper_forecast* p = nullptr;
      if (with_paper && pit != paper_forecasts().end() && pit->second.count(label))
        p = &pit->second.at(label);
      for (const auto& [model, r] : rows.items()) {
        const bool paper_row = p && model == "transformer";
        auto cell = [&](const json& ours, const double* theirs) {
          return paper_row ? triple(ours, 3) + " / " + triple(theirs) : triple(ours, 3);
        };
        md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", arrow(label), model,
                          cell(r["pcc_mean"], p ? p->pcc : nullptr), cell(r["pcc_std"], p ? p->pcc_sd : nullptr),
                          cell(r["rmse_mean"], p ? p->rmse : nullptr), cell(r["rmse_std"], p ? p->rmse_sd : nullptr),
                          fmt::format("{} / {} windows", r["pcc_undefined"].dump(), r["windows"].get<std::size_t>()));
      }
    }
    md += fmt::format("\nForecast time of P steps (CPU seconds, one thread; ours / paper, "
                      "the paper's on an i7-10700):\n\n| Model | forecaster | Avg. [s] | Std. [s] |\n|---|---|---|---|\n");
    for (const auto& [label, rows] : labels.items()) {
      for (const auto& [model, r] : rows.items()) {
        std::string avg = fmt::format("{:.6f}", r["time_mean_s"].get<double>());
        std::string sd = fmt::format("{:.6f}", r["time_std_s"].get<double>());
        if (with_paper && model == "transformer" && pit != paper_forecasts().end() && pit->second.count(label)) {
          avg += fmt::format(" / {:.4f}", pit->second.at(label).time);
          sd += fmt::format(" / {:.4f}", pit->second.at(label).time_sd);
        }
        md += fmt::format("| {} | {} | {} | {} |\n", arrow(label), model, avg, sd);
      }
    }
  }
}

void classify_section(std::string& md, const json& cl, bool with_paper, const std::string& prefix) {
  for (const auto& [set, groups] : cl.items()) {
    const auto pit = paper_classifiers().find(set);
    md += fmt::format("\n### {} (ours / paper)\n\n", set);
    md += "| Model | sliding window (vote) | prefix (whole) | filter | macro F1 (vote / prefix / filter) | best prefix [samples] (accuracy) | time per window [s] |\n";
    md += "|---|---|---|---|---|---|---|\n";
    for (const auto& [g, e] : groups.items()) {
      const paper_classify* p = nullptr;
      if (with_paper && pit != paper_classifiers().end() && pit->second.count(g)) p = &pit->second.at(g);
      std::string vote = fmt::format("{:.3f}", e["sliding_window"]["accuracy"].get<double>());
      if (p) vote += fmt::format(" / {:.2f}", p->accuracy);
      std::string best = fmt::format("{} ({:.3f})", e["prefix"]["best_prefix_samples"].get<std::size_t>(),
                                     e["prefix"]["best_accuracy"].get<double>());
      if (p) best += p->best_prefix > 0 ? fmt::format(" / ≈{}", p->best_prefix) : " / (not reached)";
      std::string time = fmt::format("{:.6f} ± {:.6f}", e["sliding_window"]["time_mean_s"].get<double>(),
                                     e["sliding_window"]["time_std_s"].get<double>());
      if (p) time += fmt::format(" / {:.4f} ± {:.4f}", p->time, p->time_sd);
      md += fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.3f} / {:.3f} / {:.3f} | {} | {} |\n", arrow(g), vote,
                        e["prefix"]["accuracy"].get<double>(), e["filter"]["accuracy"].get<double>(),
                        e["sliding_window"]["macro_f1"].get<double>(), e["prefix"]["macro_f1"].get<double>(),
                        e["filter"]["macro_f1"].get<double>(), best, time);
    }
    bool noisy = false;
    for (const auto& [g, e] : groups.items()) noisy = noisy || e["sliding_window"].contains("by_noise");
    if (noisy) {
      md += "\nAccuracy per noise level (vote / prefix / filter):\n\n| Model |";
      std::vector<std::string> levels;
      for (const auto& [lv, _] : groups.begin().value()["sliding_window"]["by_noise"].items()) levels.push_back(lv);
      for (const auto& lv : levels) md += fmt::format(" {} % |", lv);
      md += "\n|---|";
      for (std::size_t i = 0; i < levels.size(); ++i) md += "---|";
      md += "\n";
      for (const auto& [g, e] : groups.items()) {
        md += "| " + arrow(g) + " |";
        for (const auto& lv : levels) {
          md += fmt::format(" {:.3f} / {:.3f} / {:.3f} |",
                            e["sliding_window"]["by_noise"][lv]["accuracy"].get<double>(),
                            e["prefix"]["by_noise"][lv]["accuracy"].get<double>(),
                            e["filter"]["by_noise"][lv]["accuracy"].get<double>());
        }
        md += "\n";
      }
    }
    md += "\nTime to decision (samples from the start until the true class holds belief > 0.9 to the end; "
          "vote: the running vote share):\n\n| Model | vote | filter |\n|---|---|---|\n";
    for (const auto& [g, e] : groups.items()) {
      auto t = [](const json& j) {
        return fmt::format("{:.1f} ± {:.1f} ({:.0f} % decided)", j["mean_samples"].get<double>(),
                           j["std_samples"].get<double>(), 100 * j["decided"].get<double>());
      };
      md += fmt::format("| {} | {} | {} |\n", arrow(g), t(e["sliding_window"]["time_to_decision"]),
                        t(e["filter"]["time_to_decision"]));
    }
    md += fmt::format("\nFigures: `{}prefix-accuracy-{}.png`, `{}confusion-{}-<classifier>-<protocol>.png`.\n",
                      prefix, set, prefix, set);
  }
}

}  // namespace

std::string markdown_report(const json& r, const reaching_eval_options& o) {
  std::string md = "# MA-HERP evaluation on the reaching data\n\n";
  const std::string model_set =
      o.model_set.empty() ? "" : fmt::format(" (those of data set {} on every data set)", o.model_set);
  md += fmt::format(
      "Data: `{}`; models: `{}`{}. Protocol (docs/evaluation.md): W = {}, P = {}, forecast "
      "windows every {} samples; classifier windows of {} samples every {}; prefixes every {} "
      "samples; end-to-end over {} reaches (seed {}), the vote loop every {} samples, "
      "dynamics evidence from `{}`.{}\n",
      o.data.filename().string(), o.models.filename().string(), model_set, o.window, o.horizon,
      o.stride, o.class_window, o.class_stride, o.prefix_step, o.reaches, o.seed, o.loop_stride,
      dynamics_model_name(o.dynamics), o.timing ? "" : " Timing off: every time is 0.");
  if (r.contains("forecast")) {
    md +=
        "\n## Movement prediction (paper Table 1 and the forecast-time table)\n\n"
        "Per joint (q1, q2, q3), the mean and standard deviation over the windows of each "
        "window's PCC and RMSE (a mean of per-window RMSEs, not an RMSE pooled over all "
        "samples). Our Transformer row carries the paper's value after the slash; "
        "the baselines have no paper value.\n";
    forecast_section(md, r["forecast"], true);
  }
  if (r.contains("classify")) {
    md += "\n## Action classification (paper accuracy, prefix and timing tables)\n";
    classify_section(md, r["classify"], true, "");
  }
  if (r.contains("end_to_end")) {
    const auto& e = r["end_to_end"];
    md += "\n## End-to-end chain of reaches\n";
    if (e.contains("table")) {
      md += fmt::format("\nThe paper's 15-reach table (seed {}, 0 % noise, models {}): paper 14 of 15 right.\n\n"
                        "| Movement | majority vote | vote share | MA-HERP filter | belief | truth |\n|---|---|---|---|---|---|\n",
                        o.seed, e["table"]["models"].get<std::string>());
      for (const auto& row : e["table"]["rows"])
        md += fmt::format("| {} | {} | {:.2f} | {} | {:.2f} | {} |\n", arrow(row["movement"].get<std::string>()),
                          row["majority_vote"].get<std::string>(), row["vote_share"].get<double>(),
                          row["filter"].get<std::string>(), row["belief"].get<double>(),
                          row["truth"].get<std::string>());
      md += fmt::format("\nRight: majority vote {} of {}, filter {} of {}. Figures: "
                        "`end-to-end-timeline-noise0.png`, `end-to-end-reach-{{1,2,3}}-q1q{{2,3}}.png`.\n",
                        e["table"]["majority_vote"]["correct"].get<std::size_t>(),
                        e["table"]["majority_vote"]["movements"].get<std::size_t>(),
                        e["table"]["filter"]["correct"].get<std::size_t>(),
                        e["table"]["filter"]["movements"].get<std::size_t>());
    }
    md += "\n| noise | models | protocol | correct | accuracy | 95 % interval | time to decision [samples] |\n"
          "|---|---|---|---|---|---|---|\n";
    for (const auto& [noise, v] : e.items()) {
      if (noise == "table") continue;
      for (const char* p : {"majority_vote", "filter"}) {
        const auto& s = v[p];
        md += fmt::format("| {} % | {} | {} | {} / {} | {:.3f} | [{:.3f}, {:.3f}] | {:.1f} ± {:.1f} ({:.0f} % decided) |\n",
                          noise, v["models"].get<std::string>(), p, s["correct"].get<std::size_t>(),
                          s["movements"].get<std::size_t>(), s["accuracy"].get<double>(),
                          s["ci95"][0].get<double>(), s["ci95"][1].get<double>(),
                          s["time_to_decision"]["mean_samples"].get<double>(),
                          s["time_to_decision"]["std_samples"].get<double>(),
                          100 * s["time_to_decision"]["decided"].get<double>());
      }
    }
  }
  if (r.contains("generalisation")) {
    const auto& g = r["generalisation"];
    md += fmt::format("\n## Generalisation: targets uniform inside the cubes (`{}`, models {})\n",
                      g["data"].get<std::string>(), g["models"].get<std::string>());
    if (g.contains("forecast")) forecast_section(md, g["forecast"], false);
    if (g.contains("classify")) classify_section(md, g["classify"], false, "uniform-");
  }
  return md;
}

}  // namespace maherp::eval::detail
