// The end-to-end chain of reaches: simulated as the data generator chains them (each reach starts
// where the last ended), recognised by the paper's loop (forecast, classify the forecast, majority
// vote at the movement's end) and by the MA-HERP filter over the reaching task's tables.
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/intervals.hpp"
#include "maherp/runtime/predictor_evidence.hpp"
#include "maherp/sim/dataset_writer.hpp"
#include "maherp/sim/generator.hpp"
#include "maherp/timeline/timeline.hpp"
#include "maherp/runtime/sampler.hpp"
#include "reaching_detail.hpp"

namespace maherp::eval::detail {
namespace {

struct reach {
  char from = 'I', to = 'A';
  std::string label;
  std::vector<double> q;  // samples x 3, noise-free
};

const sim::target_volume& volume(const sim::generation_options& g, char name) {
  for (const auto& v : g.volumes)
    if (v.name[0] == name) return v;
  return g.volumes[0];
}

// The chain: from I, each next target volume uniform over the two others, the target uniform
// inside its cube; each reach solved from the final state of the last one, warm-started (like
// the generator) from the label's reference reach between volume centres.
std::vector<reach> simulate_chain(const reaching_eval_options& o, int count) {
  sim::arm_model arm;
  sim::generation_options gen;
  const sim::state x_initial = arm.rest_state(gen.initial_posture, gen.weights.residual);
  std::map<std::string, sim::reach_solution> refs;
  std::map<char, sim::state> centre_end;
  auto solve_ref = [&](char from, char to, const sim::state& x0) {
    sim::reach_problem pb;
    pb.x0 = x0;
    pb.target = volume(gen, to).centre;
    pb.weights = gen.weights;
    sim::reach_solution s;
    auto r = sim::solve_with_retries(arm, pb, nullptr, nullptr, gen.tolerance, &s);
    if (!r.ok) throw std::runtime_error(fmt::format("the reference reach {}_to_{} failed", from, to));
    refs[fmt::format("{}_to_{}", from, to)] = s;
    return s.x.back();
  };
  for (char v : {'A', 'B', 'C'}) centre_end[v] = solve_ref('I', v, x_initial);
  for (char a : {'A', 'B', 'C'})
    for (char b : {'A', 'B', 'C'})
      if (a != b) solve_ref(a, b, centre_end[a]);
  runtime::splitmix64_stream rng{o.seed * 0x9e3779b97f4a7c15ULL + 17};
  std::vector<reach> out;
  sim::state x0 = x_initial;
  char from = 'I';
  for (int k = 0; k < count; ++k) {
    char to;
    if (from == 'I') {
      to = "ABC"[std::min<std::uint64_t>(2, rng.next() % 3)];
    } else {
      std::string others;
      for (char c : {'A', 'B', 'C'})
        if (c != from) others += c;
      to = others[rng.next() % 2];
    }
    reach r;
    r.from = from;
    r.to = to;
    r.label = fmt::format("{}_to_{}", from, to);
    const auto& vol = volume(gen, to);
    for (int attempt = 0;; ++attempt) {
      sim::reach_problem pb;
      pb.x0 = x0;
      pb.weights = gen.weights;
      pb.target = vol.centre + sim::vec3((rng.uniform() - 0.5) * vol.side,
                                         (rng.uniform() - 0.5) * vol.side,
                                         (rng.uniform() - 0.5) * vol.side);
      sim::reach_solution s;
      const auto* ref = &refs.at(r.label);
      auto rec = sim::solve_with_retries(arm, pb, ref, ref, gen.tolerance, &s);
      if (rec.ok) {
        for (const auto& x : s.x)
          for (int j = 0; j < 3; ++j) r.q.push_back(x[j]);
        x0 = s.x.back();
        break;
      }
      if (attempt >= 10)
        throw std::runtime_error(fmt::format("reach {} of the chain failed: {}", k, rec.status));
    }
    out.push_back(std::move(r));
    from = to;
    progress(o, "simulate the chain of reaches", std::size_t(k + 1), std::size_t(count));
  }
  return out;
}

std::string composite_of(char to) { return fmt::format("reach_{}", char(to - 'A' + 'a')); }

struct reach_outcome {
  std::string truth;             // composite
  std::string vote, filtered;    // predicted composites
  std::string vote_movement;     // the level-0 label the vote decided
  double vote_share = 0, filter_belief = 0;
  std::optional<std::size_t> vote_decision, filter_decision;  // samples after the start
  std::vector<double> filter_beliefs;                        // composites x samples, reach_a..c
  // Per sample, the filter's most probable level-0 label (table index) and its posterior.
  std::vector<std::pair<int, double>> filter_movement;
  std::vector<std::pair<std::size_t, std::vector<double>>> forecasts;  // for the figures
};

// One run over the chain at one noise level.
std::vector<reach_outcome> run_chain(const reaching_eval_options& o, const std::vector<reach>& chain,
                                     int noise, model_set& models, bool keep_forecasts,
                                     const std::string& what) {
  const runtime::tables& tb = *o.reaching_tables;
  const std::size_t L = tb.label_count();
  const auto& groups = classifier_groups();
  const std::size_t W = std::size_t(o.window), P = std::size_t(o.horizon);
  auto& forecaster = *models.forecasters.at("forecaster");
  // The filter's evidence: dynamics of every label, classifier scaled likelihoods per group.
  std::unique_ptr<runtime::dynamics_evidence> dynamics;
  if (o.dynamics != dynamics_model::none) {
    auto& f = *models.forecasters.at(dynamics_stem(o.dynamics));
    std::vector<runtime::evidence_binding> b;
    for (const auto& g : groups)
      for (const auto& l : g.labels) b.push_back({*tb.find_label(l), f.info().label_index(l)});
    dynamics = std::make_unique<runtime::dynamics_evidence>(f, L, b);
  }
  std::vector<std::unique_ptr<runtime::classifier_evidence>> class_ev;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<runtime::evidence_binding> b;
    for (std::size_t i = 0; i < groups[g].labels.size(); ++i)
      b.push_back({*tb.find_label(groups[g].labels[i]), models.classes[g][i]});
    class_ev.push_back(std::make_unique<runtime::classifier_evidence>(
        *models.classifiers[g], L, b, o.class_window, false));
  }
  runtime::filter_options fo;
  fo.history = 1;
  fo.composite_samples = 0;
  fo.seed = o.seed;
  runtime::filter filt(tb, fo);
  // composite index (reach_a, reach_b, reach_c) of each stream label
  const auto& stream = tb.streams[0];
  std::vector<int> composite_of_label;
  for (int li : stream.labels) composite_of_label.push_back(tb.labels[std::size_t(li)].name.back() - 'A');
  std::vector<double> row(L), part(L);
  std::vector<float> history(W * 3), fc(P * 3), window, input;
  std::vector<float> probs;
  std::vector<reach_outcome> out;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const reach& r = chain[k];
    std::vector<double> q = r.q;
    sim::add_noise(q, noise, o.seed, r.label, k);
    const std::size_t T = q.size() / 3;
    reach_outcome ro;
    ro.truth = composite_of(r.to);
    const int truth_c = r.to - 'A';
    // The paper's loop, told where the movement starts (its classifier is the start volume's).
    std::size_t g = 0;
    while (groups[g].from != r.from) ++g;
    auto& clf = *models.classifiers[g];
    const auto& cls = models.classes[g];
    const std::size_t C = cls.size();
    probs.resize(clf.info().labels.size());
    std::vector<int> votes;
    std::vector<double> sums(C, 0.0), share(T, 1.0 / double(C));
    std::vector<std::size_t> counts(C, 0);
    int true_class = -1;
    for (std::size_t i = 0; i < C; ++i)
      if (groups[g].labels[i].back() == r.to) true_class = int(i);
    auto argmax_class = [&]() {
      std::size_t best = 0;
      for (std::size_t c = 0; c < C; ++c)
        if (probs[std::size_t(cls[c])] > probs[std::size_t(cls[best])]) best = c;
      return best;
    };
    for (std::size_t t = W; t <= T; t += std::size_t(o.loop_stride)) {
      // The forecaster is conditioned on the label the last observed window favours.
      const std::size_t cw = std::size_t(o.class_window);
      window.assign(q.begin() + std::ptrdiff_t((t - cw) * 3), q.begin() + std::ptrdiff_t(t * 3));
      if (auto e = clf.classify(window, probs)) throw std::runtime_error(*e);
      const std::size_t lead = argmax_class();
      history.assign(q.begin() + std::ptrdiff_t((t - W) * 3), q.begin() + std::ptrdiff_t(t * 3));
      if (auto e = forecaster.forecast(history, forecaster.info().label_index(groups[g].labels[lead]), fc))
        throw std::runtime_error(*e);
      if (keep_forecasts && (t - W) % 25 == 0)
        ro.forecasts.push_back({t, std::vector<double>(fc.begin(), fc.end())});
      // Incremental prefix: everything observed, then the forecast, up to the classifier's limit.
      const std::size_t max_len = std::size_t(clf.info().max_length);
      input.assign(q.begin(), q.begin() + std::ptrdiff_t(std::min(t, max_len) * 3));
      for (std::size_t s = 0; s < P && input.size() / 3 < max_len; ++s)
        input.insert(input.end(), fc.begin() + std::ptrdiff_t(s * 3), fc.begin() + std::ptrdiff_t(s * 3 + 3));
      if (auto e = clf.classify(input, probs)) throw std::runtime_error(*e);
      const std::size_t v = argmax_class();
      votes.push_back(int(v));
      for (std::size_t c = 0; c < C; ++c) sums[c] += probs[std::size_t(cls[c])];
      ++counts[v];
      const double s = true_class >= 0 ? double(counts[std::size_t(true_class)]) / double(votes.size()) : 0.0;
      for (std::size_t u = t - 1; u < std::min(T, t - 1 + std::size_t(o.loop_stride)); ++u) share[u] = s;
    }
    const int winner = majority_vote(votes, sums, C);
    ro.vote_movement = groups[g].labels[std::size_t(std::max(0, winner))];
    ro.vote = composite_of(ro.vote_movement.back());
    ro.vote_share = votes.empty() ? 0.0 : double(counts[std::size_t(std::max(0, winner))]) / double(votes.size());
    ro.vote_decision = time_to_decision(share);
    // The MA-HERP filter over the whole chain: it is not told where the movement starts.
    std::vector<double> truth_belief;
    std::array<double, 3> last{0, 0, 0};
    for (std::size_t t = 0; t < T; ++t) {
      const double* x = &q[t * 3];
      std::fill(row.begin(), row.end(), 0.0);
      if (dynamics) {
        dynamics->observe(std::span<const double>(x, 3));
        if (dynamics->evidence_at(dynamics->observed() - 1, part)) {
          // Bounded influence: one sample moves the odds of two labels by at most
          // dynamics_floor nats (Sigma_l is fitted inside movements and is far too narrow for
          // windows that straddle a movement boundary).
          double best = -std::numeric_limits<double>::infinity();
          for (int li : stream.labels) best = std::max(best, part[std::size_t(li)]);
          for (int li : stream.labels)
            row[std::size_t(li)] +=
                o.dynamics_weight * std::max(part[std::size_t(li)], best - o.dynamics_floor);
        }
      }
      for (auto& ce : class_ev) {
        ce->observe(std::span<const double>(x, 3));
        if (ce->evidence_at(ce->observed() - 1, part))
          for (std::size_t l = 0; l < L; ++l) row[l] += part[l];
      }
      filt.step(row);
      auto post = filt.label_posterior(0);
      std::array<double, 3> comp{0, 0, 0};
      for (std::size_t i = 0; i < post.size(); ++i) comp[std::size_t(composite_of_label[i])] += post[i];
      const double z = comp[0] + comp[1] + comp[2];
      for (auto& c : comp) c = z > 0 ? c / z : 1.0 / 3.0;
      truth_belief.push_back(comp[std::size_t(truth_c)]);
      if (keep_forecasts) {
        ro.filter_beliefs.insert(ro.filter_beliefs.end(), comp.begin(), comp.end());
        const std::size_t top = std::size_t(std::max_element(post.begin(), post.end()) - post.begin());
        ro.filter_movement.push_back({stream.labels[top], post[top]});
      }
      last = comp;
    }
    const std::size_t best = std::size_t(std::max_element(last.begin(), last.end()) - last.begin());
    ro.filtered = composite_of(char('A' + best));
    ro.filter_belief = last[best];
    ro.filter_decision = time_to_decision(truth_belief);
    out.push_back(std::move(ro));
    progress(o, what, k + 1, chain.size());
  }
  return out;
}

json summary(const std::vector<reach_outcome>& r, bool filter) {
  std::size_t correct = 0, decided = 0;
  std::vector<double> ttd;
  for (const auto& x : r) {
    correct += (filter ? x.filtered : x.vote) == x.truth;
    const auto& d = filter ? x.filter_decision : x.vote_decision;
    if (d) {
      ++decided;
      ttd.push_back(double(*d));
    }
  }
  // No movements: the whole of [0, 1].
  const auto ci =
      runtime::wilson_interval(correct, r.size()).value_or(runtime::proportion_interval{});
  auto m = mean_and_sd_or_zero(ttd);
  return json{{"movements", r.size()},
              {"correct", correct},
              {"accuracy", r.empty() ? 0.0 : double(correct) / double(r.size())},
              {"ci95", {ci.low, ci.high}},
              {"time_to_decision", {{"mean_samples", m.mean}, {"std_samples", m.sd},
                                    {"decided", r.empty() ? 0.0 : double(decided) / double(r.size())}}}};
}

// The timeline of the table run: truth; the filter's movements (its most probable level-0 label
// at each sample, on-line, as runs; confidence the mean posterior over the run) and composites;
// the vote's movements and composites (it is told where each movement starts); the filter's
// composite beliefs.
void timeline_figure(const reaching_eval_options& o, const std::vector<reach>& chain,
                     const std::vector<reach_outcome>& r, int noise) {
  runtime::intervals_file f;
  f.task = o.reaching_tables->task;
  f.dt = o.reaching_tables->dt;
  const std::string arm = o.reaching_tables->streams[0].name;
  runtime::track truth{"truth", {}}, filtered{"filter", {}}, vote{"majority vote", {}};
  std::int64_t start = 0;
  int run_label = -1;
  std::int64_t run_start = 0;
  double run_sum = 0;
  auto close_run = [&](std::int64_t end) {
    if (run_label >= 0 && end > run_start)
      filtered.intervals.push_back({o.reaching_tables->labels[std::size_t(run_label)].name, 0, arm,
                                    run_start, end, run_sum / double(end - run_start)});
  };
  for (std::size_t k = 0; k < r.size(); ++k) {
    const std::int64_t T = std::int64_t(chain[k].q.size() / 3);
    truth.intervals.push_back({chain[k].label, 0, arm, start, start + T, 1.0});
    truth.intervals.push_back({r[k].truth, 1, std::nullopt, start, start + T, 1.0});
    for (std::size_t t = 0; t < r[k].filter_movement.size(); ++t) {
      const auto [label, p] = r[k].filter_movement[t];
      const std::int64_t at = start + std::int64_t(t);
      if (label != run_label) {
        close_run(at);
        run_label = label;
        run_start = at;
        run_sum = 0;
      }
      run_sum += p;
    }
    filtered.intervals.push_back({r[k].filtered, 1, std::nullopt, start, start + T, r[k].filter_belief});
    vote.intervals.push_back({r[k].vote_movement, 0, arm, start, start + T, r[k].vote_share});
    vote.intervals.push_back({r[k].vote, 1, std::nullopt, start, start + T, r[k].vote_share});
    start += T;
  }
  close_run(start);
  f.tracks = {truth, filtered, vote};
  runtime::beliefs b;
  b.track = "filter";
  b.labels = {"reach_a", "reach_b", "reach_c"};
  b.level = 1;
  for (const auto& x : r) b.values.insert(b.values.end(), x.filter_beliefs.begin(), x.filter_beliefs.end());
  f.belief_sets.push_back(b);
  if (!runtime::validate_intervals(f).empty()) f.belief_sets.clear();
  write_output(o, fmt::format("end-to-end-{}-noise{}.intervals.json", r.size(), noise),
               runtime::write_intervals(f));
  timeline::render_options ro;
  ro.title = fmt::format("{} consecutive reaches at {} % noise: truth, MA-HERP filter, majority vote",
                         r.size(), noise);
  auto png = timeline::render_timeline(f, ro);
  if (!png) throw std::runtime_error("timeline figure: " + png.error());
  write_output(o, fmt::format("end-to-end-timeline-noise{}.png", noise), *png);
}

}  // namespace

json end_to_end(const reaching_eval_options& o, std::map<std::string, model_set>& models) {
  json out;
  const int count = std::max(o.reaches, o.table_reaches);
  const auto chain = simulate_chain(o, count);
  auto models_for = [&](int noise) -> model_set& {
    if (noise > 0 && models.count("D-0-10-30")) return models.at("D-0-10-30");
    if (models.count("D-0")) return models.at("D-0");
    return models.begin()->second;
  };
  // The table run: the first table_reaches reaches of the chain, without noise.
  if (o.table_reaches > 0) {
    std::vector<reach> first(chain.begin(), chain.begin() + o.table_reaches);
    auto& m = models_for(0);
    auto r = run_chain(o, first, 0, m, true, "end-to-end table run");
    json rows = json::array();
    for (std::size_t k = 0; k < r.size(); ++k)
      rows.push_back({{"movement", first[k].label}, {"truth", r[k].truth},
                      {"majority_vote", r[k].vote}, {"vote_share", r[k].vote_share},
                      {"filter", r[k].filtered}, {"belief", r[k].filter_belief}});
    out["table"] = {{"noise", 0}, {"models", m.dataset}, {"rows", rows},
                    {"majority_vote", summary(r, false)}, {"filter", summary(r, true)}};
    timeline_figure(o, first, r, 0);
    for (std::size_t k = 0; k < std::min<std::size_t>(3, r.size()); ++k)
      configuration_plot(o, fmt::format("end-to-end-reach-{}", k + 1),
                         fmt::format("reach {}: {} (black: generated motion, red: forecasts every "
                                     "25 samples)",
                                     k + 1, first[k].label),
                         first[k].q, r[k].forecasts);
  }
  std::vector<reach> all(chain.begin(), chain.begin() + o.reaches);
  for (int noise : o.noise) {
    auto& m = models_for(noise);
    auto r = run_chain(o, all, noise, m, false, fmt::format("end-to-end at {} % noise", noise));
    out[std::to_string(noise)] = {{"models", m.dataset},
                                  {"majority_vote", summary(r, false)},
                                  {"filter", summary(r, true)}};
  }
  return out;
}

}  // namespace maherp::eval::detail
