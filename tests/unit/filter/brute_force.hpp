// Brute force over every joint segmentation of the first T samples: a depth-first walk over the
// events of the model (docs/filter.md), each event weighted by chain(e) times psi of the pairs it
// decides (relations from basic_relation_between on the intervals' endpoints), divided by W, the
// sum over every event from the same state; dead-end histories stop there.
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables.hpp"

namespace filter_test {

using namespace maherp::runtime;

struct bf_segment {
  int stream, label;        // table label
  std::int64_t start, end;  // end = -1 while open
};

struct brute_force_result {
  // [t][stream][label position + 1 for ended (last)] filtered marginals at t given X_0..t.
  std::vector<std::vector<std::vector<double>>> marginal;
  // [t][stream][r - 1]
  std::vector<std::vector<std::vector<double>>> run;
  std::vector<double> log_evidence;  // log p(X_0..t) under the prior conditioned on survival
  // The most probable path up to T - 1: its segments (open ones end at T), and log weight.
  std::vector<bf_segment> map_segments;
  double map_log_weight = -INFINITY;
  // Posterior over complete paths at T - 1: segments and weight, for posterior-sample tests.
  std::vector<std::pair<std::vector<bf_segment>, double>> paths;
};

inline double bf_hazard(const tables& t, int label, int r) {
  const auto& d = t.labels[static_cast<std::size_t>(label)].duration;
  if (r < d.min) return 0;
  if (r >= d.max) return 1;
  double surv = 0;
  for (int k = r; k <= d.max; ++k) surv += d.pmf[static_cast<std::size_t>(k - d.min)];
  return surv > 0 ? d.pmf[static_cast<std::size_t>(r - d.min)] / surv : 1;
}

inline brute_force_result brute_force(const tables& t, const std::vector<std::vector<double>>& ev,
                                      bool keep_paths = false) {
  const int S = static_cast<int>(t.streams.size());
  const int T = static_cast<int>(ev.size());
  brute_force_result out;
  out.marginal.assign(static_cast<std::size_t>(T), {});
  out.run.assign(static_cast<std::size_t>(T), {});
  std::vector<double> joint(static_cast<std::size_t>(T), 0.0),
      surv(static_cast<std::size_t>(T), 0.0);
  int maxd = 1;
  for (const auto& l : t.labels) maxd = std::max(maxd, l.duration.max);
  for (int k = 0; k < T; ++k) {
    for (int s = 0; s < S; ++s) {
      out.marginal[static_cast<std::size_t>(k)].push_back(
          std::vector<double>(t.streams[static_cast<std::size_t>(s)].labels.size() + 1, 0.0));
      out.run[static_cast<std::size_t>(k)].push_back(
          std::vector<double>(static_cast<std::size_t>(maxd), 0.0));
    }
  }
  // Current open segment per stream: index into segs, -1 when ended.
  std::vector<bf_segment> segs;
  std::vector<int> open(static_cast<std::size_t>(S), -1);
  auto pos_of = [&](int s, int label) {
    const auto& L = t.streams[static_cast<std::size_t>(s)].labels;
    return static_cast<int>(std::find(L.begin(), L.end(), label) - L.begin());
  };
  // An event: per stream -2 continue, -1 end the stream, n >= 0 a new label position; -3 ended.
  std::function<void(int, double, double)> walk = [&](int time, double prior, double loglik) {
    // Record sample `time`.
    double ll = loglik;
    for (int s = 0; s < S; ++s)
      if (open[static_cast<std::size_t>(s)] >= 0)
        ll += ev[static_cast<std::size_t>(time)][static_cast<std::size_t>(
            segs[static_cast<std::size_t>(open[static_cast<std::size_t>(s)])].label)];
    const double w = prior * std::exp(ll);
    surv[static_cast<std::size_t>(time)] += prior;
    joint[static_cast<std::size_t>(time)] += w;
    for (int s = 0; s < S; ++s) {
      auto& m = out.marginal[static_cast<std::size_t>(time)][static_cast<std::size_t>(s)];
      const int o = open[static_cast<std::size_t>(s)];
      if (o < 0) {
        m.back() += w;
      } else {
        const auto& sg = segs[static_cast<std::size_t>(o)];
        m[static_cast<std::size_t>(pos_of(s, sg.label))] += w;
        out.run[static_cast<std::size_t>(time)][static_cast<std::size_t>(s)]
               [static_cast<std::size_t>(time - sg.start)] += w;
      }
    }
    if (time == T - 1) {
      if (w > 0 && std::log(w) > out.map_log_weight) {
        out.map_log_weight = std::log(w);
        out.map_segments = segs;
        for (auto& sg : out.map_segments)
          if (sg.end < 0) sg.end = T;
      }
      if (keep_paths && w > 0) {
        auto p = segs;
        for (auto& sg : p)
          if (sg.end < 0) sg.end = T;
        out.paths.emplace_back(std::move(p), w);
      }
      return;
    }
    // Enumerate events time -> time + 1.
    const std::int64_t now = time + 1;  // the boundary: ending segments end at now
    std::vector<std::vector<std::pair<int, double>>> opts(static_cast<std::size_t>(S));
    for (int s = 0; s < S; ++s) {
      const int o = open[static_cast<std::size_t>(s)];
      if (o < 0) {
        opts[static_cast<std::size_t>(s)].push_back({-3, 1.0});
        continue;
      }
      const auto& sg = segs[static_cast<std::size_t>(o)];
      const auto& st = t.streams[static_cast<std::size_t>(s)];
      const double h = bf_hazard(t, sg.label, static_cast<int>(now - sg.start));
      if (h < 1) opts[static_cast<std::size_t>(s)].push_back({-2, 1 - h});
      const std::size_t L = st.labels.size();
      const std::size_t from = static_cast<std::size_t>(pos_of(s, sg.label));
      for (std::size_t n = 0; n <= L; ++n) {
        const double p = h * st.transition(from, n);
        if (p > 0)
          opts[static_cast<std::size_t>(s)].push_back({n == L ? -1 : static_cast<int>(n), p});
      }
    }
    // All combinations, their weights w(e).
    std::vector<std::vector<int>> events;
    std::vector<double> weights;
    std::vector<int> pick(static_cast<std::size_t>(S), 0);
    while (true) {
      double w0 = 1;
      std::vector<int> e(static_cast<std::size_t>(S));
      for (int s = 0; s < S; ++s) {
        e[static_cast<std::size_t>(s)] =
            opts[static_cast<std::size_t>(s)]
                [static_cast<std::size_t>(pick[static_cast<std::size_t>(s)])]
                    .first;
        w0 *= opts[static_cast<std::size_t>(s)]
                  [static_cast<std::size_t>(pick[static_cast<std::size_t>(s)])]
                      .second;
      }
      // The intervals after the event: ending ones get end = now, continuing ones a later end
      // (now + 1 stands for "unknown but later"), new ones start at now.
      struct iv {
        int stream, label;
        std::int64_t s, e;
        bool ending, fresh;
      };
      std::vector<iv> ivs;
      for (int s = 0; s < S; ++s) {
        const int o = open[static_cast<std::size_t>(s)];
        const int c = e[static_cast<std::size_t>(s)];
        if (o < 0) continue;
        const auto& sg = segs[static_cast<std::size_t>(o)];
        ivs.push_back({s, sg.label, sg.start, c == -2 ? now + 1 : now, c != -2, false});
        if (c >= 0)
          ivs.push_back({s,
                         t.streams[static_cast<std::size_t>(s)].labels[static_cast<std::size_t>(c)],
                         now, now + 1, false, true});
      }
      double psi = 1;
      for (std::size_t a = 0; a < ivs.size(); ++a)
        for (std::size_t b = a + 1; b < ivs.size(); ++b) {
          const auto &x = ivs[a], &y = ivs[b];
          bool decided = false;
          if (x.fresh && y.fresh) continue;  // two new segments: nothing known yet
          if (x.fresh || y.fresh) {
            const auto& old = x.fresh ? y : x;
            decided = old.ending;  // a segment ending now meets one starting now
          } else {
            if (x.stream == y.stream) continue;
            decided = x.ending || y.ending;  // intersecting; known once the first ends
          }
          if (!decided) continue;
          // Orient from the earlier-listed to the other; the relation from endpoints.
          const int k = basic_relation_between(x.s, x.e, y.s, y.e);
          psi *= t.plausibility(x.label, y.label, k);
        }
      if (w0 * psi > 0) {
        events.push_back(e);
        weights.push_back(w0 * psi);
      }
      int s = 0;
      for (; s < S; ++s) {
        if (++pick[static_cast<std::size_t>(s)] <
            static_cast<int>(opts[static_cast<std::size_t>(s)].size()))
          break;
        pick[static_cast<std::size_t>(s)] = 0;
      }
      if (s == S) break;
    }
    double W = 0;
    for (double x : weights) W += x;
    if (!(W > 0)) return;  // dead end
    for (std::size_t k = 0; k < events.size(); ++k) {
      const auto saved_open = open;
      const std::size_t saved_size = segs.size();
      std::vector<std::pair<int, std::int64_t>> closed;
      for (int s = 0; s < S; ++s) {
        const int c = events[k][static_cast<std::size_t>(s)];
        const int o = open[static_cast<std::size_t>(s)];
        if (o < 0 || c == -2) continue;
        segs[static_cast<std::size_t>(o)].end = now;
        closed.push_back({o, -1});
        if (c >= 0) {
          open[static_cast<std::size_t>(s)] = static_cast<int>(segs.size());
          segs.push_back(
              {s, t.streams[static_cast<std::size_t>(s)].labels[static_cast<std::size_t>(c)], now,
               -1});
        } else {
          open[static_cast<std::size_t>(s)] = -1;
        }
      }
      walk(time + 1, prior * weights[k] / W, ll);
      for (auto& c : closed) segs[static_cast<std::size_t>(c.first)].end = -1;
      segs.resize(saved_size);
      open = saved_open;
    }
  };
  for (int s = 0; s < S; ++s) {
    (void)s;
  }
  // t = 0: every stream draws its first label.
  std::function<void(int, double)> start = [&](int s, double w) {
    if (s == S) {
      walk(0, w, 0.0);
      return;
    }
    const auto& st = t.streams[static_cast<std::size_t>(s)];
    for (std::size_t i = 0; i < st.labels.size(); ++i) {
      if (!(st.initial[i] > 0)) continue;
      open[static_cast<std::size_t>(s)] = static_cast<int>(segs.size());
      segs.push_back({s, st.labels[i], 0, -1});
      start(s + 1, w * st.initial[i]);
      segs.pop_back();
    }
  };
  start(0, 1.0);
  for (int k = 0; k < T; ++k) {
    for (auto& m : out.marginal[static_cast<std::size_t>(k)])
      for (double& x : m) x /= joint[static_cast<std::size_t>(k)];
    for (auto& m : out.run[static_cast<std::size_t>(k)])
      for (double& x : m) x /= joint[static_cast<std::size_t>(k)];
    out.log_evidence.push_back(std::log(joint[static_cast<std::size_t>(k)]) -
                               std::log(surv[static_cast<std::size_t>(k)]));
  }
  return out;
}

// The events from a joint state (per stream the open segment's label and start, label -1 when
// ended) at the boundary `now` (ending segments end at now), with their weights w(e) (chain times
// psi of the pairs decided, relations from the endpoints). Per stream: -3 stays ended, -2
// continues, -1 ends the stream, n >= 0 a new segment of label position n.
inline std::vector<std::pair<std::vector<int>, double>> bf_events(
    const tables& t, const std::vector<std::pair<int, std::int64_t>>& open, std::int64_t now) {
  const std::size_t S = open.size();
  std::vector<std::vector<std::pair<int, double>>> opts(S);
  for (std::size_t s = 0; s < S; ++s) {
    const auto [label, start] = open[s];
    if (label < 0) {
      opts[s].push_back({-3, 1.0});
      continue;
    }
    const auto& st = t.streams[s];
    const double h = bf_hazard(t, label, static_cast<int>(now - start));
    if (h < 1) opts[s].push_back({-2, 1 - h});
    const std::size_t L = st.labels.size();
    const auto from = static_cast<std::size_t>(
        std::find(st.labels.begin(), st.labels.end(), label) - st.labels.begin());
    for (std::size_t n = 0; n <= L; ++n) {
      const double p = h * st.transition(from, n);
      if (p > 0) opts[s].push_back({n == L ? -1 : static_cast<int>(n), p});
    }
  }
  std::vector<std::pair<std::vector<int>, double>> out;
  std::vector<std::size_t> pick(S, 0);
  while (true) {
    std::vector<int> e(S);
    double w = 1;
    for (std::size_t s = 0; s < S; ++s) {
      e[s] = opts[s][pick[s]].first;
      w *= opts[s][pick[s]].second;
    }
    struct iv {
      int stream, label;
      std::int64_t s, e;
      bool ending, fresh;
    };
    std::vector<iv> ivs;
    for (std::size_t s = 0; s < S; ++s) {
      if (open[s].first < 0) continue;
      ivs.push_back({static_cast<int>(s), open[s].first, open[s].second, e[s] == -2 ? now + 1 : now,
                     e[s] != -2, false});
      if (e[s] >= 0)
        ivs.push_back({static_cast<int>(s), t.streams[s].labels[static_cast<std::size_t>(e[s])],
                       now, now + 1, false, true});
    }
    for (std::size_t a = 0; a < ivs.size(); ++a)
      for (std::size_t b = a + 1; b < ivs.size(); ++b) {
        const auto &x = ivs[a], &y = ivs[b];
        bool decided;
        if (x.fresh && y.fresh) continue;
        if (x.fresh || y.fresh)
          decided = (x.fresh ? y : x).ending;
        else
          decided = x.stream != y.stream && (x.ending || y.ending);
        if (decided)
          w *= t.plausibility(x.label, y.label, basic_relation_between(x.s, x.e, y.s, y.e));
      }
    if (w > 0) out.emplace_back(e, w);
    std::size_t s = 0;
    for (; s < S; ++s) {
      if (++pick[s] < opts[s].size()) break;
      pick[s] = 0;
    }
    if (s == S) break;
  }
  return out;
}

// P(sample `now` lies in the hull of an instance of composite c) over the brute-force posterior
// of every path (the sampler's instance search on each path's segments).
inline double bf_in_instance(const tables& t, const brute_force_result& bf, int composite, std::int64_t now) {
  double hit = 0, total = 0;
  for (const auto& [segs, w] : bf.paths) {
    sample_result r;
    for (const auto& sg : segs) r.intervals.push_back({sg.label, 0, sg.stream, sg.start, sg.end, {}});
    find_composite_instances(t, r, 20000);
    total += w;
    for (const auto& x : r.intervals)
      if (x.level == 1 && t.labels[static_cast<std::size_t>(x.label)].composite == composite && x.start <= now &&
          now < x.end) {
        hit += w;
        break;
      }
  }
  return hit / total;
}


}  // namespace filter_test
