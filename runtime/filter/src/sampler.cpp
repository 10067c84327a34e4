// The timeline sampler: semi-Markov segments per stream, then a bounded greedy composite search.
#include "maherp/runtime/sampler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>

#include "relations.hpp"

namespace maherp::runtime {

using filter_detail::psi;

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

random_source::random_source(std::uint64_t seed) {
  std::uint64_t st = seed;
  for (auto& s : s_) s = splitmix64(st);
}

std::uint64_t random_source::next() {
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double random_source::uniform() {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

std::size_t random_source::discrete(std::span<const double> weights) {
  double total = 0;
  for (double w : weights) total += w;
  const double u = uniform() * total;
  double running = 0;
  std::size_t last_positive = 0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (!(weights[k] > 0)) continue;
    running += weights[k];
    last_positive = k;
    if (u < running) return k;
  }
  return last_positive;  // u fell past the rounded running sum
}

namespace {

relation_mask composition_mask(const level_table& level, int a, int b) {
  relation_mask out = all_relations;
  for (const auto& r : level.composition) {
    if (r.confidence < 1.0) continue;
    if (r.a == a && r.b == b)
      out &= a == b ? static_cast<relation_mask>(r.relations | converse_mask(r.relations))
                    : r.relations;
    else if (r.a == b && r.b == a)
      out &= converse_mask(r.relations);
  }
  return out;
}

// The greedy search for instances of the composites of one level among the intervals of the
// level below (see docs/tables.md, "Sampling").
class instance_search {
 public:
  instance_search(const tables& t, std::vector<sampled_interval>& all, std::uint64_t budget)
      : t_(t), all_(all), budget_(budget) {}

  void run(int level, const std::vector<int>& children, sample_result& r) {
    order_ = children;
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const auto &x = all_[static_cast<std::size_t>(a)], &y = all_[static_cast<std::size_t>(b)];
      return std::tie(x.start, x.end, x.stream, x.label, a) <
             std::tie(y.start, y.end, y.stream, y.label, b);
    });
    used_.assign(order_.size(), false);
    std::vector<const composite_table*> composites;
    for (const auto& c : t_.composites)
      if (c.level == level) composites.push_back(&c);
    for (std::size_t p = 0; p < order_.size(); ++p) {
      for (const composite_table* c : composites) {
        if (used_[p]) break;
        const int label = child(p).label;
        for (std::size_t k0 = 0; k0 < c->slots.size() && !used_[p]; ++k0) {
          const auto& alts = c->slots[k0].labels;
          if (std::find(alts.begin(), alts.end(), label) == alts.end()) continue;
          if (find(*c, p, k0, r)) commit(*c, level);
        }
      }
    }
  }

 private:
  const sampled_interval& child(std::size_t pos) const {
    return all_[static_cast<std::size_t>(order_[pos])];
  }

  // Assigns the anchor (position p, the instance's earliest child in sort order) to slot k0 and
  // fills the other slots by depth-first search in slot order.
  bool find(const composite_table& c, std::size_t p, std::size_t k0, sample_result& r) {
    const std::size_t S = c.slots.size();
    assigned_.assign(S, npos);
    assigned_[k0] = p;
    anchor_ = p;
    nodes_ = 0;
    const std::int64_t start = child(p).start;
    bool ok = child(p).end - start <= c.duration_max && dfs(c, 0, start, child(p).end);
    r.search_nodes += nodes_;
    if (!ok && nodes_ > budget_) ++r.budget_exhausted;
    return ok;
  }

  bool dfs(const composite_table& c, std::size_t slot, std::int64_t start, std::int64_t hull_end) {
    const std::size_t S = c.slots.size();
    while (slot < S && assigned_[slot] != npos) ++slot;
    if (slot == S) return hull_end - start >= c.duration_min;
    if (++nodes_ > budget_) return false;
    const auto& alts = c.slots[slot].labels;
    for (std::size_t q = anchor_ + 1; q < order_.size(); ++q) {
      // Every candidate looked at counts, so the budget bounds the work, not only the depth.
      if (++nodes_ > budget_) return false;
      const auto& x = child(q);
      // Sorted by start: nothing later fits into a hull of at most duration_max samples.
      if (x.start - start >= c.duration_max) break;
      if (used_[q] || std::find(alts.begin(), alts.end(), x.label) == alts.end()) continue;
      if (std::max(hull_end, x.end) - start > c.duration_max) continue;
      if (std::find(assigned_.begin(), assigned_.end(), q) != assigned_.end()) continue;
      bool fits = true;
      for (std::size_t o = 0; o < S && fits; ++o) {
        if (assigned_[o] == npos) continue;
        const auto& y = child(assigned_[o]);
        const int k = basic_relation_between(x.start, x.end, y.start, y.end);
        fits = instance_pair_allowed(t_, c, slot, o, x.label, y.label, k);
      }
      if (!fits) continue;
      assigned_[slot] = q;
      if (dfs(c, slot + 1, start, std::max(hull_end, x.end))) return true;
      assigned_[slot] = npos;
      if (nodes_ > budget_) return false;
    }
    return false;
  }

  void commit(const composite_table& c, int level) {
    sampled_interval out;
    out.label = c.label;
    out.level = level;
    out.start = std::numeric_limits<std::int64_t>::max();
    out.end = std::numeric_limits<std::int64_t>::min();
    for (std::size_t pos : assigned_) {
      used_[pos] = true;
      out.children.push_back(order_[pos]);
      out.start = std::min(out.start, child(pos).start);
      out.end = std::max(out.end, child(pos).end);
    }
    all_.push_back(std::move(out));
  }

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  const tables& t_;
  std::vector<sampled_interval>& all_;
  std::uint64_t budget_;
  std::vector<int> order_;
  std::vector<bool> used_;
  std::vector<std::size_t> assigned_;
  std::size_t anchor_ = 0;  // the instance's earliest child; every other child comes after it
  std::uint64_t nodes_ = 0;
};

}  // namespace

bool instance_pair_allowed(const tables& t, const composite_table& c, std::size_t i, std::size_t j,
                           int li, int lj, int k) {
  const auto bit = static_cast<relation_mask>(1u << k);
  if (!(c.relation(i, j) & bit)) return false;
  if (!(t.admissible_mask(static_cast<std::size_t>(li), static_cast<std::size_t>(lj)) & bit))
    return false;
  const auto h = static_cast<std::size_t>(c.level);
  return h < t.levels.size() && (composition_mask(t.levels[h], li, lj) & bit);
}

namespace {

// The level-0 prior of docs/filter.md as a Markov chain on the product state, simulated event by
// event. The state of stream s is `ended` or its open segment (label, start); the run length at
// the step t-1 -> t is r = t - start.
class joint_chain {
 public:
  struct stream_state {
    bool active = false;
    std::size_t local = 0;  // index into stream_table::labels
    int label = 0;
    std::int64_t start = 0;
  };

  explicit joint_chain(const tables& t) : t_(t) {}

  // t = 0: each stream draws its first label from `initial`; no pair is decided yet.
  void start(random_source& rng) {
    state_.assign(t_.streams.size(), {});
    for (std::size_t s = 0; s < t_.streams.size(); ++s) {
      const auto& st = t_.streams[s];
      if (st.labels.empty()) continue;
      const std::size_t first = rng.discrete(st.initial);
      state_[s] = {true, first, st.labels[first], 0};
    }
  }

  // The hazard h_l(r) of the open segment of stream s at the step to sample t.
  double hazard(std::size_t s, std::int64_t t) const {
    const auto& d = t_.labels[static_cast<std::size_t>(state_[s].label)].duration;
    const std::int64_t r = t - state_[s].start;
    if (r < d.min) return 0.0;
    if (r >= d.max) return 1.0;
    return d.hazard[static_cast<std::size_t>(r - d.min)];
  }

  // One step t-1 -> t: draws an event with probability w(e) / W (w = chain weight times psi over
  // the pairs the event decides) and applies it, appending each ended segment [start, t) through
  // `ended`. False on a dead end (W = 0), the state unchanged. `too_many` is set when more
  // streams may end at once than the enumeration supports.
  template <class on_ended>
  bool step(std::int64_t t, random_source& rng, on_ended&& ended, bool& too_many) {
    candidates_.clear();
    hazards_.clear();
    for (std::size_t s = 0; s < state_.size(); ++s) {
      if (!state_[s].active) continue;
      const double h = hazard(s, t);
      if (h > 0) {
        candidates_.push_back(s);
        hazards_.push_back(h);
      }
    }
    if (candidates_.empty()) return true;  // every stream continues: W = 1, nothing decided
    const std::size_t k = candidates_.size();
    if (k > max_joint_endings) {
      too_many = true;
      return false;
    }
    // Events grouped by the set E of streams whose segment ends (a bit mask over candidates_).
    // Given E, every factor but the next labels is fixed, and each ending stream's next label
    // meets every segment of E and nothing else (two new segments start together: undecided), so
    // the next labels are independent given E and their weights sum per stream.
    const std::size_t subsets = std::size_t{1} << k;
    subset_weights_.assign(subsets, 0.0);
    for (std::size_t m = 1; m < subsets; ++m) subset_weights_[m] = subset_weight(m, t);
    {
      double w = 1.0;  // the empty set: every candidate continues, no pair decided
      for (std::size_t i = 0; i < k; ++i) w *= 1.0 - hazards_[i];
      subset_weights_[0] = w;
    }
    double total = 0;
    for (double w : subset_weights_) total += w;
    if (!(total > 0)) return false;
    const std::size_t m = rng.discrete(subset_weights_);
    // Every next label is drawn against the segments that end now, before any state changes.
    chosen_.assign(k, 0);
    for (std::size_t i = 0; i < k; ++i) {
      if (!(m >> i & 1)) continue;
      next_weights(candidates_[i], m, next_);
      chosen_[i] = rng.discrete(next_);
    }
    for (std::size_t i = 0; i < k; ++i) {
      if (!(m >> i & 1)) continue;
      const std::size_t s = candidates_[i];
      ended(s, state_[s].label, state_[s].start, t);
      const auto& st = t_.streams[s];
      if (chosen_[i] == st.labels.size())
        state_[s].active = false;  // `end`: absorbing
      else
        state_[s] = {true, chosen_[i], st.labels[chosen_[i]], t};
    }
    return true;
  }

  const std::vector<stream_state>& state() const { return state_; }
  void restore(const std::vector<stream_state>& s) { state_ = s; }

  // More ending streams at one step than this is refused: the enumeration costs 2^k.
  static constexpr std::size_t max_joint_endings = 12;

 private:
  // The weights of the next label of ending stream s (its labels, then `end`) given the set m of
  // ending candidates: p(next | l) times psi(a, next, meets) for every ending segment a.
  void next_weights(std::size_t s, std::size_t m, std::vector<double>& out) const {
    const auto& st = t_.streams[s];
    const std::size_t n = st.labels.size();
    out.resize(n + 1);
    for (std::size_t j = 0; j <= n; ++j) {
      double w = st.transition(state_[s].local, j);
      if (j < n && w > 0) {
        for (std::size_t i = 0; i < candidates_.size() && w > 0; ++i)
          if (m >> i & 1)
            w *= psi(t_, state_[candidates_[i]].label, st.labels[j], allen::basic::meets);
      }
      out[j] = w;
    }
  }

  double subset_weight(std::size_t m, std::int64_t t) {
    const std::size_t k = candidates_.size();
    double w = 1.0;
    for (std::size_t i = 0; i < k && w > 0; ++i) w *= (m >> i & 1) ? hazards_[i] : 1.0 - hazards_[i];
    if (!(w > 0)) return 0.0;
    // Pairs decided because a segment of E ends at t while the other is still open, or both end.
    for (std::size_t i = 0; i < k && w > 0; ++i) {
      if (!(m >> i & 1)) continue;
      const auto& a = state_[candidates_[i]];
      for (std::size_t u = 0; u < state_.size() && w > 0; ++u) {
        const auto& b = state_[u];
        if (u == candidates_[i] || !b.active) continue;
        const auto pos = std::find(candidates_.begin(), candidates_.end(), u);
        const bool b_ends = pos != candidates_.end() && (m >> (pos - candidates_.begin()) & 1);
        if (b_ends && u < candidates_[i]) continue;  // that pair is scored from u's side
        // An open segment ends after t: any end past t gives the same relation.
        const allen::basic rel = allen::relation_between(a.start, t, b.start, b_ends ? t : t + 1);
        w *= psi(t_, a.label, b.label, rel);
      }
    }
    // Each ending stream's next label (or `end`), summed over its choices.
    for (std::size_t i = 0; i < k && w > 0; ++i) {
      if (!(m >> i & 1)) continue;
      next_weights(candidates_[i], m, scratch_);
      double sum = 0;
      for (double x : scratch_) sum += x;
      w *= sum;
    }
    return w;
  }

  const tables& t_;
  std::vector<stream_state> state_;
  std::vector<std::size_t> candidates_, chosen_;
  std::vector<double> hazards_, subset_weights_, next_, scratch_;
};

// The sampler enumerates the 2^k joint events of k streams ending at one sample.
sample_result too_many_endings(sample_result r) {
  r.failure = fmt::format(
      "more than {} streams may end a segment at the same sample; the sampler enumerates 2^k "
      "events and supports at most that many",
      joint_chain::max_joint_endings);
  r.intervals.clear();
  return r;
}

}  // namespace

sample_result sample_timeline(const tables& t, const sample_options& opts) {
  sample_result r;
  const std::int64_t T = opts.duration;
  if (T > 0 && !t.streams.empty()) {
    random_source rng(opts.seed);
    joint_chain chain(t);
    bool done = false;
    std::int64_t last_dead_end = -1;
    for (std::uint64_t attempt = 0; attempt <= opts.max_rejections && !done; ++attempt) {
      if (attempt > 0) ++r.rejections;
      r.intervals.clear();
      chain.start(rng);
      bool too_many = false;
      auto keep = [&](std::size_t s, int label, std::int64_t start, std::int64_t end) {
        r.intervals.push_back({label, 0, static_cast<int>(s), start, end, {}});
      };
      bool alive = true;
      for (std::int64_t time = 1; time < T && alive; ++time) {
        alive = chain.step(time, rng, keep, too_many);
        if (!alive) last_dead_end = time;
      }
      if (too_many) return too_many_endings(std::move(r));
      if (!alive) continue;
      // Beyond T: the segments open at T - 1 are continued by the same chain until each has
      // ended, so that they are kept whole and their relations obey the rules; segments that start
      // at T or later are not part of the timeline. A dead end here redraws only this extension
      // (at most 100 times, then the whole draw).
      const auto at_horizon = chain.state();
      const std::size_t kept = r.intervals.size();
      const std::uint64_t extension_tries = std::min<std::uint64_t>(opts.max_rejections, 100);
      for (std::uint64_t ext = 0; ext <= extension_tries && !done; ++ext) {
        chain.restore(at_horizon);
        r.intervals.resize(kept);
        std::vector<bool> open(at_horizon.size());
        std::size_t still_open = 0;
        for (std::size_t s = 0; s < open.size(); ++s) still_open += open[s] = at_horizon[s].active;
        auto keep_tail = [&](std::size_t s, int label, std::int64_t start, std::int64_t end) {
          if (start >= T) return;
          r.intervals.push_back({label, 0, static_cast<int>(s), start, end, {}});
          open[s] = false;
          --still_open;
        };
        bool ok = true;
        for (std::int64_t time = T; still_open > 0 && ok; ++time) {
          ok = chain.step(time, rng, keep_tail, too_many);
          if (!ok) last_dead_end = time;
        }
        if (too_many) return too_many_endings(std::move(r));
        done = ok;
      }
    }
    if (!done) {
      r.failure = fmt::format(
          "every one of {} draws reached a dead end (last at sample {}): the hard rules leave no "
          "way to continue some segment",
          opts.max_rejections + 1, last_dead_end);
      r.intervals.clear();
      return r;
    }
    // Stream by stream in time order.
    std::stable_sort(r.intervals.begin(), r.intervals.end(),
                     [](const sampled_interval& a, const sampled_interval& b) {
                       return std::tie(a.stream, a.start) < std::tie(b.stream, b.start);
                     });
  }
  find_composite_instances(t, r, opts.search_budget);
  return r;
}

void find_composite_instances(const tables& t, sample_result& r, std::uint64_t search_budget) {
  instance_search search(t, r.intervals, search_budget);
  for (std::size_t h = 1; h < t.levels.size(); ++h) {
    std::vector<int> below;
    for (std::size_t i = 0; i < r.intervals.size(); ++i)
      if (r.intervals[i].level == static_cast<int>(h) - 1) below.push_back(static_cast<int>(i));
    search.run(static_cast<int>(h), below, r);
  }
}

intervals_file to_intervals_file(const tables& t, const sample_result& r, std::string track) {
  intervals_file f;
  f.task = t.task;
  f.dt = t.dt;
  std::vector<std::string> names;
  for (const auto& l : t.labels) names.push_back(l.name);
  f.labels = std::move(names);
  runtime::track tr;
  tr.name = std::move(track);
  for (const auto& x : r.intervals) {
    interval iv;
    iv.label = t.labels[static_cast<std::size_t>(x.label)].name;
    iv.level = x.level;
    if (x.stream >= 0) iv.stream = t.streams[static_cast<std::size_t>(x.stream)].name;
    iv.start = x.start;
    iv.end = x.end;
    iv.confidence = 1.0;
    tr.intervals.push_back(std::move(iv));
  }
  f.tracks.push_back(std::move(tr));
  return f;
}

result<std::int64_t> parse_sample_duration(std::string_view text, double dt) {
  auto fail = [](std::string reason) { return result<std::int64_t>::fail(std::move(reason)); };
  std::size_t k = 0;
  while (k < text.size() && ((text[k] >= '0' && text[k] <= '9') || text[k] == '.' ||
                             text[k] == 'e' || text[k] == 'E' ||
                             ((text[k] == '+' || text[k] == '-') && k > 0 &&
                              (text[k - 1] == 'e' || text[k - 1] == 'E')))) {
    // 'e' may also start no unit we know, so a trailing 'e' is left to the unit check below.
    ++k;
  }
  std::string_view number = text.substr(0, k), unit = text.substr(k);
  while (!unit.empty() && unit.front() == ' ') unit.remove_prefix(1);
  double value = 0;
  auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (number.empty() || ec != std::errc() || ptr != number.data() + number.size() ||
      !std::isfinite(value)) {
    return fail(fmt::format(
        "'{}' is not a duration; write a number with a unit, e.g. 30s, 500ms or 100samples", text));
  }
  if (!(dt > 0)) {
    return fail("the tables have no valid dt");
  }
  double samples = 0;
  if (unit == "s")
    samples = value / dt;
  else if (unit == "ms")
    samples = value * 1e-3 / dt;
  else if (unit == "samples") {
    if (value != std::floor(value)) {
      return fail(fmt::format("'{}' is not a whole number of samples", text));
    }
    samples = value;
  } else {
    return fail(unit.empty()
                    ? fmt::format("the duration '{}' needs a unit: s, ms or samples (e.g. {}s)",
                                  text, number)
                    : fmt::format("unknown unit '{}' in '{}'; use s, ms or samples", unit, text));
  }
  const double rounded = std::round(samples);
  if (!(rounded >= 1)) {
    return fail(fmt::format("the duration '{}' is shorter than one sample (dt = {} s)", text, dt));
  }
  if (rounded > static_cast<double>(max_sample_duration)) {
    return fail(fmt::format("the duration '{}' is {} samples; at most {} are supported", text,
                            rounded, max_sample_duration));
  }
  return result<std::int64_t>::ok(static_cast<std::int64_t>(rounded));
}

}  // namespace maherp::runtime
