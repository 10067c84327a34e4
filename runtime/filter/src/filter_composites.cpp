// Composite beliefs without an exact form: forward filtering, backward sampling of the level-0
// past over a window of the longest composite hull, the sampler's instance search on each sample,
// and the frequency with which the current sample lies in an instance's hull (docs/filter.md).
#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "filter_detail.hpp"
#include "kernels.hpp"
#include "maherp/runtime/sampler.hpp"

namespace maherp::runtime::filter_detail {

namespace {
// Floats of forward history the Monte Carlo may keep (256 MiB).
constexpr double max_ring_entries = 64.0 * 1024 * 1024;
}  // namespace

void composite_monte_carlo::setup(engine& e) {
  const tables& t = *e.t;
  std::int64_t span = 0;
  for (std::size_t c = 0; c < t.composites.size(); ++c)
    if (!e.comp.exact[c]) span = std::max<std::int64_t>(span, t.composites[c].duration_max);
  if (span == 0) return;
  span += 1;
  const auto chains = chains_of(e);
  double entries = 0;
  for (const auto* c : chains)
    entries += static_cast<double>(c->states) * static_cast<double>(span);
  if (entries > max_ring_entries || e.o.composite_samples <= 0) {
    e.notes.push_back(fmt::format(
        "composite beliefs of multi-slot composites would keep {:.0f} MiB of forward history: "
        "not computed",
        entries * 4 / 1048576));
    return;
  }
  e.mc.on = true;
  e.mc.window = span;
  // Rolled forward far enough that every segment of an instance covering the current sample
  // (hull at most window - 1 samples) has ended; segments still open after it start too late to
  // be in one and are left out.
  int longest = 1;
  for (const auto& m : e.streams) longest = std::max(longest, m.max_duration);
  e.mc.future = span - 1 + longest;
  if (!e.product) {
    e.mc.survival.assign(e.streams.size(), {});
    e.mc.cumulative_end.assign(e.streams.size(), {});
    for (std::size_t s = 0; s < e.streams.size(); ++s) {
      const stream_model& m = e.streams[s];
      const std::size_t L = m.label_count();
      for (std::size_t i = 0; i < L; ++i) {
        double c = 0;
        for (std::size_t n = 0; n <= L; ++n) c += e.kernels[s].psi_next[i * (L + 1) + n];
        const std::size_t M = static_cast<std::size_t>(m.max_run[i]);
        std::vector<double> S(M + 1, 0.0), C(M + 1, 0.0);
        double surv = 1;
        for (std::size_t d = 1; d <= M; ++d) {
          const std::size_t j = m.offset[i] + d - 1;
          S[d] = surv;
          C[d] = C[d - 1] + surv * e.kernels[s].q[j] * c;
          surv *= e.kernels[s].g[j];
        }
        e.mc.survival[s].push_back(std::move(S));
        e.mc.cumulative_end[s].push_back(std::move(C));
      }
    }
  }
  e.mc.ring.resize(chains.size());
  e.mc.pred_row.resize(chains.size());
  e.mc.pred_col.resize(chains.size());
  e.mc.pred_prob.resize(chains.size());
  for (std::size_t k = 0; k < chains.size(); ++k) {
    const product_chain& c = *chains[k];
    e.mc.ring[k].assign(static_cast<std::size_t>(span) * c.states, 0.0f);
    // The transpose: for every y its predecessors x with P(x -> y).
    auto& row = e.mc.pred_row[k];
    row.assign(c.states + 1, 0);
    for (std::uint32_t y : c.col) ++row[y + 1];
    for (std::size_t y = 0; y < c.states; ++y) row[y + 1] += row[y];
    auto fill = row;
    e.mc.pred_col[k].assign(c.col.size(), 0);
    e.mc.pred_prob[k].assign(c.col.size(), 0.0);
    for (std::size_t x = 0; x < c.states; ++x)
      for (std::uint64_t q = c.row[x]; q < c.row[x + 1]; ++q) {
        const std::uint64_t at = fill[c.col[q]]++;
        e.mc.pred_col[k][at] = static_cast<std::uint32_t>(x);
        e.mc.pred_prob[k][at] = c.prob[q];
      }
  }
}

void composite_monte_carlo::record(engine& e) {
  if (!e.mc.on) return;
  const std::int64_t t = e.seen - 1;
  const std::size_t slot = static_cast<std::size_t>(t % e.mc.window);
  for (std::size_t k = 0; k < e.mc.ring.size(); ++k) {
    const std::size_t N = e.mc.ring[k].size() / static_cast<std::size_t>(e.mc.window);
    float* dst = e.mc.ring[k].data() + slot * N;
    const belief_view b = e.forward->belief(e, k);
    for (std::size_t x = 0; x < N; ++x) dst[x] = static_cast<float>(b.values[x] * b.scale);
  }
}

namespace {

template <class T>
std::size_t draw(random_source& rng, const T* w, std::size_t n) {
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) total += w[i];
  double u = rng.uniform() * total;
  std::size_t last = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(w[i] > 0)) continue;
    last = i;
    if (u < w[i]) return i;
    u -= w[i];
  }
  return last;
}

// One posterior sample of the states of chain k over samples first .. now into path: x_now from
// the filtered belief, then x_u proportional to alpha_u(x) P(x -> x_{u+1}).
void backward_sample(const engine& e, std::size_t k, std::int64_t first, std::int64_t now,
                     random_source& rng, std::vector<std::uint32_t>& path, std::vector<double>& w) {
  const std::size_t S = e.mc.ring[k].size() / static_cast<std::size_t>(e.mc.window);
  const std::size_t span = static_cast<std::size_t>(now - first + 1);
  path.assign(span, 0);
  const float* a_now = e.mc.ring[k].data() + static_cast<std::size_t>(now % e.mc.window) * S;
  path[span - 1] = static_cast<std::uint32_t>(draw(rng, a_now, S));
  for (std::int64_t u = now - 1; u >= first; --u) {
    const std::uint32_t y = path[static_cast<std::size_t>(u + 1 - first)];
    const float* a = e.mc.ring[k].data() + static_cast<std::size_t>(u % e.mc.window) * S;
    const auto b = e.mc.pred_row[k][y], end = e.mc.pred_row[k][y + 1];
    w.assign(static_cast<std::size_t>(end - b), 0.0);
    for (auto q = b; q < end; ++q) w[q - b] = a[e.mc.pred_col[k][q]] * e.mc.pred_prob[k][q];
    const std::size_t pick = draw(rng, w.data(), w.size());
    path[static_cast<std::size_t>(u - first)] = pick < w.size()
                                                    ? e.mc.pred_col[k][b + pick]
                                                    : path[static_cast<std::size_t>(u + 1 - first)];
  }
}

// Appends `steps` states drawn from the chain's continuation of path.back(); false at a dead end
// (a state without successors).
bool roll_forward(const product_chain& c, random_source& rng, std::int64_t steps,
                  std::vector<std::uint32_t>& path) {
  for (std::int64_t j = 0; j < steps; ++j) {
    const std::uint32_t x = path.back();
    const auto b = c.row[x], end = c.row[x + 1];
    if (b == end) return false;
    double u = rng.uniform();
    auto pick = end - 1;
    for (auto q = b; q < end; ++q) {
      if (u < c.prob[q]) {
        pick = q;
        break;
      }
      u -= c.prob[q];
    }
    path.push_back(c.col[pick]);
  }
  return true;
}

// Per-stream mode: the future of stream s from its state `x` (local) at `now`, segment by
// segment under the stream's own chain: the open segment's final duration d >= r with
// P(d) = S(d) q(d) c_l / S(r) (one binary search in C), then the next label from
// p(n | l) psi(l, n, meets) / c_l (or `end`), and so on. Appends the segments whose (exclusive)
// end is at most `until`, as the rollout over samples up to `until` closes them; false at a dead
// end (the draw falls in the missing ending mass, 1 - (C(max) - C(r - 1)) / S(r)).
bool roll_segments(const engine& e, std::size_t s, random_source& rng, std::size_t x,
                   std::int64_t now, std::int64_t until, sample_result& r) {
  const stream_model& m = e.streams[s];
  const std::size_t L = m.label_count();
  int i = m.state_label[x];
  if (i < 0) return true;  // ended: no future
  int run = m.state_run[x];
  std::int64_t start = now - run + 1;
  while (true) {
    const auto& S = e.mc.survival[s][static_cast<std::size_t>(i)];
    const auto& C = e.mc.cumulative_end[s][static_cast<std::size_t>(i)];
    const std::size_t rr = static_cast<std::size_t>(run);
    if (!(S[rr] > 0)) return false;
    const double target = C[rr - 1] + rng.uniform() * S[rr];
    // Beyond the ending mass: a dead end, unless what is missing is only rounding.
    if (target > C.back() && C.back() - C[rr - 1] < S[rr] * (1 - 1e-12)) return false;
    auto it = std::lower_bound(C.begin() + static_cast<std::ptrdiff_t>(rr), C.end(), target);
    if (it == C.end()) --it;
    const auto d = static_cast<std::int64_t>(it - C.begin());
    const std::int64_t end = start + d;
    if (end > until) return true;  // still open after `until`: left out, and all after it
    r.intervals.push_back({m.labels[static_cast<std::size_t>(i)], 0, m.stream, start, end, {}});
    // What follows: a label n or `end`, by p(n | l) psi(l, n, meets).
    const double* row = e.kernels[s].psi_next.data() + static_cast<std::size_t>(i) * (L + 1);
    double total = 0;
    for (std::size_t n = 0; n <= L; ++n) total += row[n];
    double u = rng.uniform() * total;
    std::size_t next = L;
    for (std::size_t n = 0; n <= L; ++n) {
      if (!(row[n] > 0)) continue;
      next = n;
      if (u < row[n]) break;
      u -= row[n];
    }
    if (next == L) return true;  // the stream ends
    i = static_cast<int>(next);
    run = 1;
    start = end;
  }
}

// The level-0 segments of each stream of chain c along path (its first state at sample `first`;
// the first segment started r - 1 samples before). A segment still open at the path's end ends
// there, or with drop_open is left out.
void append_segments(const product_chain& c, const std::vector<std::uint32_t>& path,
                     std::int64_t first, bool drop_open, sample_result& r) {
  for (std::size_t s = 0; s < c.streams.size(); ++s) {
    const int stream = c.streams[s]->stream;
    path_segments(
        c, s, path, first, [](std::size_t) { return false; },
        [&](int label, std::int64_t start, std::int64_t end, bool open) {
          if (!(drop_open && open)) r.intervals.push_back({label, 0, stream, start, end, {}});
        });
  }
}

}  // namespace

void composite_monte_carlo::estimate(engine& e) {
  if (!e.mc.on || e.seen == 0) return;
  const tables& t = *e.t;
  const auto chains = chains_of(e);
  const std::int64_t now = e.seen - 1;
  const std::int64_t first = std::max<std::int64_t>({0, now - e.mc.window + 1, e.mc.last_cut});
  const int N = e.o.composite_samples;
  std::uint64_t st = e.o.seed ^ static_cast<std::uint64_t>(now);
  random_source rng(splitmix64(st));
  std::vector<int> hits(t.composites.size(), 0), projected_hits(t.composites.size(), 0);
  std::vector<std::vector<std::int64_t>> starts(t.composites.size());
  std::vector<double> w;
  std::vector<std::uint32_t> path;
  std::vector<std::vector<std::uint32_t>> paths(chains.size());
  // The projection's rollouts (and its redraws after a dead end) use a generator of their own,
  // so that composite_active draws exactly what it drew without them.
  std::uint64_t st2 = e.o.seed ^ static_cast<std::uint64_t>(now) ^ 0x70726f6a65637465ULL;
  random_source rng2(splitmix64(st2));
  int accepted = 0;
  constexpr int max_redraws = 100;
  // The composites without an exact form whose instance holds `now` in r: counted once each.
  const auto count = [&](const sample_result& r, std::vector<int>& into,
                         std::vector<std::vector<std::int64_t>>* at) {
    std::vector<char> seen(t.composites.size(), 0);
    for (const auto& x : r.intervals) {
      if (x.level == 0 || !(x.start <= now && now < x.end)) continue;
      const int ci = t.labels[static_cast<std::size_t>(x.label)].composite;
      if (ci < 0 || e.comp.exact[static_cast<std::size_t>(ci)] ||
          seen[static_cast<std::size_t>(ci)])
        continue;
      seen[static_cast<std::size_t>(ci)] = 1;
      ++into[static_cast<std::size_t>(ci)];
      if (at) (*at)[static_cast<std::size_t>(ci)].push_back(x.start);
    }
  };
  for (int n = 0; n < N; ++n) {
    sample_result r;
    for (std::size_t k = 0; k < chains.size(); ++k) {
      backward_sample(e, k, first, now, rng, paths[k], w);
      append_segments(*chains[k], paths[k], first, false, r);
    }
    find_composite_instances(t, r, sample_options{}.search_budget);
    count(r, hits, &starts);
    // The projection: the same past continued by a rollout; where that reaches a dead end the
    // whole sample (past and future) is drawn again.
    bool ok = false;
    for (int attempt = 0; attempt < max_redraws && !ok; ++attempt) {
      r.intervals.clear();
      ok = true;
      for (std::size_t k = 0; k < chains.size() && ok; ++k) {
        if (attempt == 0)
          path = paths[k];
        else
          backward_sample(e, k, first, now, rng2, path, w);
        if (!e.product) {
          // One stream's chain: its past without the open segment, then the future segment by
          // segment (the open one first).
          append_segments(*chains[k], path, first, true, r);
          ok = roll_segments(e, k, rng2, path.back(), now, now + e.mc.future, r);
          continue;
        }
        ok = roll_forward(*chains[k], rng2, e.mc.future, path);
        if (ok) append_segments(*chains[k], path, first, true, r);
      }
    }
    if (!ok) continue;
    ++accepted;
    find_composite_instances(t, r, sample_options{}.search_budget);
    count(r, projected_hits, nullptr);
  }
  for (std::size_t ci = 0; ci < t.composites.size(); ++ci) {
    if (e.comp.exact[ci]) continue;
    const auto& c = t.composites[ci];
    const auto& lv = t.levels[static_cast<std::size_t>(c.level)];
    const auto pos = static_cast<std::size_t>(
        std::find(lv.labels.begin(), lv.labels.end(), c.label) - lv.labels.begin());
    const double p = static_cast<double>(hits[ci]) / N;
    e.comp.active[static_cast<std::size_t>(c.level)][pos] = p;
    e.comp.error[static_cast<std::size_t>(c.level)][pos] = std::sqrt(p * (1 - p) / N);
    auto& v = starts[ci];
    std::sort(v.begin(), v.end());
    std::int64_t best = -1;
    std::size_t best_count = 0;
    for (std::size_t i = 0; i < v.size();) {
      std::size_t j = i;
      while (j < v.size() && v[j] == v[i]) ++j;
      if (j - i > best_count) {
        best_count = j - i;
        best = v[i];
      }
      i = j;
    }
    e.comp.start[ci] = best;
    const auto h = static_cast<std::size_t>(c.level);
    const double q = accepted > 0 ? static_cast<double>(projected_hits[ci]) / accepted : std::nan("");
    e.comp.projected[h][pos] = q;
    e.comp.projected_error[h][pos] =
        accepted > 0 ? std::sqrt(q * (1 - q) / accepted) : std::nan("");
  }
}

}  // namespace maherp::runtime::filter_detail

namespace maherp::runtime::filter_detail {

// The projected belief of single-slot composites (docs/filter.md, "Composite beliefs"): per
// composite and stream holding slot labels, v(x) = P(the current segment of the stream will end
// with a duration in the composite's hull bounds, its label in the slot) and
// u(x) = P(it will end at all, no dead end before), both under the chain's continuation from x.
// They depend on x only (the chain is time-homogeneous), so they are computed here once by the
// recursion over the run length, longest first:
//   v(x) = sum over successors y: P(x -> y) * (the segment continues in y ? v(y) : [r in bounds]).
void composite_beliefs::setup_projection(engine& e) {
  const tables& t = *e.t;
  e.comp.projections.assign(t.composites.size(), {});
  for (std::size_t ci = 0; ci < t.composites.size(); ++ci) {
    if (!e.comp.exact[ci]) continue;
    const auto& comp = t.composites[ci];
    const auto in_slot = [&](int label) {
      const auto& ls = comp.slots[0].labels;
      return std::find(ls.begin(), ls.end(), label) != ls.end();
    };
    const int a = comp.duration_min, b = comp.duration_max;
    for (std::size_t s = 0; s < e.streams.size(); ++s) {
      const stream_model& m = e.streams[s];
      bool any = false;
      for (int l : m.labels) any = any || in_slot(l);
      if (!any) continue;
      composite_beliefs::projection p;
      p.stream = static_cast<int>(s);
      if (!e.product) {
        // The stream's own chain: continue with g, end (duration r) with q * c_i.
        const std::size_t L = m.label_count();
        p.v.assign(m.states, 0.0);
        p.u.assign(m.states, 0.0);
        p.u[m.ended()] = 1;
        for (std::size_t i = 0; i < L; ++i) {
          double c = 0;
          for (std::size_t n = 0; n <= L; ++n) c += e.kernels[s].psi_next[i * (L + 1) + n];
          const bool slot = in_slot(m.labels[i]);
          double vn = 0, un = 0;
          for (int r = m.max_run[i]; r >= 1; --r) {
            const std::size_t j = m.offset[i] + static_cast<std::size_t>(r - 1);
            const double g = e.kernels[s].g[j], q = e.kernels[s].q[j];
            un = q * c + g * un;
            vn = (slot && r >= a && r <= b ? q * c : 0.0) + g * vn;
            p.u[j] = un;
            p.v[j] = slot ? vn : 0.0;
            if (un < 1 - 1e-12) p.dead_ends = true;
          }
          if (slot) p.ranges.emplace_back(m.offset[i], static_cast<std::size_t>(m.max_run[i]));
        }
      } else {
        const product_chain& c = e.exact.chain;
        const std::size_t N = c.states;
        p.v.assign(N, 0.0);
        p.u.assign(N, 1.0);
        p.dead_ends = c.has_dead_ends;
        p.ranges.emplace_back(0, N);
        // Bucket the states by the stream's run length (0: ended), then longest first.
        std::vector<std::size_t> bucket(static_cast<std::size_t>(m.max_duration) + 2, 0);
        for (std::size_t x = 0; x < N; ++x)
          ++bucket[static_cast<std::size_t>(m.state_run[c.local(x, s)]) + 1];
        for (std::size_t r = 1; r < bucket.size(); ++r) bucket[r] += bucket[r - 1];
        std::vector<std::uint32_t> order(N);
        auto fill = bucket;
        for (std::size_t x = 0; x < N; ++x)
          order[fill[static_cast<std::size_t>(m.state_run[c.local(x, s)])]++] =
              static_cast<std::uint32_t>(x);
        for (int r = m.max_duration; r >= 1; --r) {
          for (std::size_t k = bucket[static_cast<std::size_t>(r)];
               k < bucket[static_cast<std::size_t>(r) + 1]; ++k) {
            const std::size_t x = order[k];
            const std::size_t jx = c.local(x, s);
            const int i = m.state_label[jx];
            const bool count = in_slot(m.labels[static_cast<std::size_t>(i)]) && r >= a && r <= b;
            double vv = 0, uu = 0;
            for (std::uint64_t q = c.row[x]; q < c.row[x + 1]; ++q) {
              const std::size_t y = c.col[q];
              const std::size_t jy = c.local(y, s);
              if (jy == jx + 1 && m.state_label[jy] == i) {
                vv += c.prob[q] * p.v[y];
                uu += c.prob[q] * p.u[y];
              } else {
                uu += c.prob[q];
                if (count) vv += c.prob[q];
              }
            }
            p.v[x] = in_slot(m.labels[static_cast<std::size_t>(i)]) ? vv : 0.0;
            p.u[x] = uu;
          }
        }
      }
      p.unit_v = true;
      for (const auto& [off, n] : p.ranges)
        p.unit_v = p.unit_v && std::all_of(p.v.begin() + static_cast<std::ptrdiff_t>(off),
                                           p.v.begin() + static_cast<std::ptrdiff_t>(off + n),
                                           [](double x) { return x == 1.0; });
      e.comp.projections[ci].push_back(std::move(p));
    }
  }
}

// projected from the current filtered belief: per stream sum_x alpha(x) v(x), divided by
// sum_x alpha(x) u(x) where dead ends are possible; summed over the streams holding slot labels
// (clipped to 1). NaN for the composites it does not cover.
void composite_beliefs::project(engine& e) {
  using kernels::dot_range;
  using kernels::sum_of_dots;
  const tables& t = *e.t;
  for (std::size_t ci = 0; ci < t.composites.size(); ++ci) {
    const auto& comp = t.composites[ci];
    const auto& lv = t.levels[static_cast<std::size_t>(comp.level)];
    const auto pos = static_cast<std::size_t>(
        std::find(lv.labels.begin(), lv.labels.end(), comp.label) - lv.labels.begin());
    double& out = e.comp.projected[static_cast<std::size_t>(comp.level)][pos];
    if (!e.comp.exact[ci]) {
      // By Monte Carlo in composite_monte_carlo::estimate (NaN where that is off).
      out = std::nan("");
      e.comp.projected_error[static_cast<std::size_t>(comp.level)][pos] = std::nan("");
      continue;
    }
    double total = 0;
    for (const auto& p : e.comp.projections[ci]) {
      const auto s = static_cast<std::size_t>(p.stream);
      const belief_view b = e.forward->belief(e, s);
      const double* a = b.values;
      const double scale = b.scale;
      double num = 0;
      num += p.unit_v ? sum_of_dots<true>(a, p.v.data(), p.ranges)
                      : sum_of_dots<false>(a, p.v.data(), p.ranges);
      num *= scale;
      if (p.dead_ends) {
        const double den = dot_range(a, p.u.data(), p.u.size()) * scale;
        num = den > 0 ? num / den : 0.0;
      }
      total += num;
    }
    out = std::clamp(total, 0.0, 1.0);
  }
}

}  // namespace maherp::runtime::filter_detail

namespace maherp::runtime::filter_detail {

void composite_beliefs::setup(const tables& t) {
  active.resize(t.levels.size());
  error.resize(t.levels.size());
  projected.resize(t.levels.size());
  for (std::size_t h = 0; h < t.levels.size(); ++h) {
    projected[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), std::nan(""));
    active[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), 0.0);
    error[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), 0.0);
    projected_error.resize(t.levels.size());
    projected_error[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), 0.0);
  }
  start.assign(t.composites.size(), -1);
  exact.assign(t.composites.size(), 0);
  for (std::size_t c = 0; c < t.composites.size(); ++c) {
    const auto& ct = t.composites[c];
    bool level0 = ct.level == 1 && ct.slots.size() == 1;
    if (level0)
      for (int l : ct.slots[0].labels)
        level0 = level0 && t.labels[static_cast<std::size_t>(l)].level == 0;
    exact[c] = level0 ? 1 : 0;
  }
}

// Composite beliefs where they are exact: single-slot composites over level-0 labels. The open
// segment counts as ending at t + 1, so its hull is r samples long.
void composite_beliefs::exact_active(engine& e) {
  const tables& t = *e.t;
  const std::size_t S = e.streams.size();
  for (std::size_t h = 1; h < t.levels.size(); ++h) {
    std::fill(active[h].begin(), active[h].end(), 0.0);
    std::fill(error[h].begin(), error[h].end(), 0.0);
  }
  for (std::size_t ci = 0; ci < t.composites.size(); ++ci) {
    const auto& c = t.composites[ci];
    const auto& lv = t.levels[static_cast<std::size_t>(c.level)];
    const auto pos = static_cast<std::size_t>(
        std::find(lv.labels.begin(), lv.labels.end(), c.label) - lv.labels.begin());
    start[ci] = -1;
    if (!exact[ci]) {
      // Estimated below by forward filtering, backward sampling (NaN when that is off).
      active[static_cast<std::size_t>(c.level)][pos] = std::nan("");
      continue;
    }
    double total = 0, best = 0;
    for (std::size_t s = 0; s < S; ++s) {
      const stream_model& m = e.streams[s];
      for (std::size_t i = 0; i < m.label_count(); ++i) {
        if (std::find(c.slots[0].labels.begin(), c.slots[0].labels.end(), m.labels[i]) ==
            c.slots[0].labels.end())
          continue;
        for (int r = std::max(1, c.duration_min); r <= std::min(m.max_run[i], c.duration_max);
             ++r) {
          const double p = e.forward->mass(e, s, m.offset[i] + static_cast<std::size_t>(r - 1));
          total += p;
          if (p > best) {
            best = p;
            start[ci] = e.seen - r;
          }
        }
      }
    }
    active[static_cast<std::size_t>(c.level)][pos] = total;
  }
}

}  // namespace maherp::runtime::filter_detail
