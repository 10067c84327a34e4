// Composite beliefs without an exact form: forward filtering, backward sampling of the level-0
// past over a window of the longest composite hull, the sampler's instance search on each sample,
// and the frequency with which the current sample lies in an instance's hull (docs/filter.md).
#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "filter_detail.hpp"
#include "maherp/runtime/sampler.hpp"

namespace maherp::runtime::filter_detail {

namespace {
// Floats of forward history the Monte Carlo may keep (256 MiB).
constexpr double max_ring_entries = 64.0 * 1024 * 1024;
}  // namespace

void setup_composite_monte_carlo(engine& e) {
  const tables& t = *e.t;
  std::int64_t window = 0;
  for (std::size_t c = 0; c < t.composites.size(); ++c)
    if (!e.comp_exact[c]) window = std::max<std::int64_t>(window, t.composites[c].duration_max);
  if (window == 0) return;
  window += 1;
  const auto chains = chains_of(e);
  double entries = 0;
  for (const auto* c : chains)
    entries += static_cast<double>(c->states) * static_cast<double>(window);
  if (entries > max_ring_entries || e.o.composite_samples <= 0) {
    e.notes.push_back(fmt::format(
        "composite beliefs of multi-slot composites would keep {:.0f} MiB of forward history: "
        "not computed",
        entries * 4 / 1048576));
    return;
  }
  e.mc_on = true;
  e.mc_window = window;
  e.mc_ring.resize(chains.size());
  e.mc_pred_row.resize(chains.size());
  e.mc_pred_col.resize(chains.size());
  e.mc_pred_prob.resize(chains.size());
  for (std::size_t k = 0; k < chains.size(); ++k) {
    const product_chain& c = *chains[k];
    e.mc_ring[k].assign(static_cast<std::size_t>(window) * c.states, 0.0f);
    // The transpose: for every y its predecessors x with P(x -> y).
    auto& row = e.mc_pred_row[k];
    row.assign(c.states + 1, 0);
    for (std::uint32_t y : c.col) ++row[y + 1];
    for (std::size_t y = 0; y < c.states; ++y) row[y + 1] += row[y];
    auto fill = row;
    e.mc_pred_col[k].assign(c.col.size(), 0);
    e.mc_pred_prob[k].assign(c.col.size(), 0.0);
    for (std::size_t x = 0; x < c.states; ++x)
      for (std::uint64_t q = c.row[x]; q < c.row[x + 1]; ++q) {
        const std::uint64_t at = fill[c.col[q]]++;
        e.mc_pred_col[k][at] = static_cast<std::uint32_t>(x);
        e.mc_pred_prob[k][at] = c.prob[q];
      }
  }
}

void record_composite_history(engine& e) {
  if (!e.mc_on) return;
  const std::int64_t t = e.seen - 1;
  const std::size_t slot = static_cast<std::size_t>(t % e.mc_window);
  for (std::size_t k = 0; k < e.mc_ring.size(); ++k) {
    const std::size_t N = e.mc_ring[k].size() / static_cast<std::size_t>(e.mc_window);
    float* dst = e.mc_ring[k].data() + slot * N;
    if (e.product) {
      for (std::size_t x = 0; x < N; ++x) dst[x] = static_cast<float>(e.alpha[x]);
    } else {
      const double sc = e.s_scale[k];
      for (std::size_t x = 0; x < N; ++x) dst[x] = static_cast<float>(e.s_alpha[k][x] * sc);
    }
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

}  // namespace

void composite_monte_carlo(engine& e) {
  if (!e.mc_on || e.seen == 0) return;
  const tables& t = *e.t;
  const auto chains = chains_of(e);
  const std::int64_t now = e.seen - 1;
  const std::int64_t first = std::max<std::int64_t>({0, now - e.mc_window + 1, e.last_cut});
  const int N = e.o.composite_samples;
  std::uint64_t st = e.o.seed ^ static_cast<std::uint64_t>(now);
  random_source rng(splitmix64(st));
  std::vector<int> hits(t.composites.size(), 0);
  std::vector<std::vector<std::int64_t>> starts(t.composites.size());
  std::vector<double> w;
  std::vector<std::uint32_t> path;
  for (int n = 0; n < N; ++n) {
    sample_result r;
    for (std::size_t k = 0; k < chains.size(); ++k) {
      const product_chain& c = *chains[k];
      const std::size_t S = c.states;
      const std::size_t span = static_cast<std::size_t>(now - first + 1);
      path.assign(span, 0);
      // x_now from the filtered belief, then x_u proportional to alpha_u(x) P(x -> x_{u+1}).
      const float* a_now = e.mc_ring[k].data() + static_cast<std::size_t>(now % e.mc_window) * S;
      path[span - 1] = static_cast<std::uint32_t>(draw(rng, a_now, S));
      for (std::int64_t u = now - 1; u >= first; --u) {
        const std::uint32_t y = path[static_cast<std::size_t>(u + 1 - first)];
        const float* a = e.mc_ring[k].data() + static_cast<std::size_t>(u % e.mc_window) * S;
        const auto b = e.mc_pred_row[k][y], end = e.mc_pred_row[k][y + 1];
        w.assign(static_cast<std::size_t>(end - b), 0.0);
        for (auto q = b; q < end; ++q) w[q - b] = a[e.mc_pred_col[k][q]] * e.mc_pred_prob[k][q];
        const std::size_t pick = draw(rng, w.data(), w.size());
        path[static_cast<std::size_t>(u - first)] =
            pick < w.size() ? e.mc_pred_col[k][b + pick]
                            : path[static_cast<std::size_t>(u + 1 - first)];
      }
      // Segments of each stream of this chain; the first starts r - 1 samples before `first`.
      for (std::size_t s = 0; s < c.streams.size(); ++s) {
        const stream_model& m = *c.streams[s];
        std::int64_t start = -1;
        int label = -1;
        for (std::size_t u = 0; u <= span; ++u) {
          int li = -1, run = 0;
          if (u < span) {
            const std::size_t j = c.local(path[u], s);
            li = m.state_label[j];
            run = m.state_run[j];
          }
          const std::int64_t time = first + static_cast<std::int64_t>(u);
          const bool boundary = u == span || li < 0 || run == 1;
          if (boundary && label >= 0) {
            r.intervals.push_back({label, 0, m.stream, start, time, {}});
            label = -1;
          }
          if (u < span && li >= 0 && (boundary || label < 0)) {
            label = m.labels[static_cast<std::size_t>(li)];
            start = time - run + 1;
          }
        }
      }
    }
    find_composite_instances(t, r, sample_options{}.search_budget);
    std::vector<char> seen(t.composites.size(), 0);
    for (const auto& x : r.intervals) {
      if (x.level == 0 || !(x.start <= now && now < x.end)) continue;
      const int ci = t.labels[static_cast<std::size_t>(x.label)].composite;
      if (ci < 0 || e.comp_exact[static_cast<std::size_t>(ci)] ||
          seen[static_cast<std::size_t>(ci)])
        continue;
      seen[static_cast<std::size_t>(ci)] = 1;
      ++hits[static_cast<std::size_t>(ci)];
      starts[static_cast<std::size_t>(ci)].push_back(x.start);
    }
  }
  for (std::size_t ci = 0; ci < t.composites.size(); ++ci) {
    if (e.comp_exact[ci]) continue;
    const auto& c = t.composites[ci];
    const auto& lv = t.levels[static_cast<std::size_t>(c.level)];
    const auto pos = static_cast<std::size_t>(
        std::find(lv.labels.begin(), lv.labels.end(), c.label) - lv.labels.begin());
    const double p = static_cast<double>(hits[ci]) / N;
    e.comp_active[static_cast<std::size_t>(c.level)][pos] = p;
    e.comp_error[static_cast<std::size_t>(c.level)][pos] = std::sqrt(p * (1 - p) / N);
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
    e.comp_start[ci] = best;
  }
}

}  // namespace maherp::runtime::filter_detail
