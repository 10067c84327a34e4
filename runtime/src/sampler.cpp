// The timeline sampler: semi-Markov segments per stream, then a bounded greedy composite search.
#include "maherp/runtime/sampler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>

namespace maherp::runtime {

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

// Each stream draws from its own generator, so adding a stream leaves the others' draws unchanged.
std::uint64_t stream_seed(std::uint64_t seed, std::size_t stream) {
  std::uint64_t st = static_cast<std::uint64_t>(stream) + 1;
  return seed ^ splitmix64(st);
}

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

sample_result sample_timeline(const tables& t, const sample_options& opts) {
  sample_result r;
  const std::int64_t T = opts.duration;
  for (std::size_t s = 0; s < t.streams.size(); ++s) {
    const auto& st = t.streams[s];
    const std::size_t n = st.labels.size();
    if (n == 0 || T <= 0) continue;
    random_source rng(stream_seed(opts.seed, s));
    std::size_t current = rng.discrete(st.initial);
    std::int64_t time = 0;
    while (time < T) {
      const int label = st.labels[current];
      const auto& d = t.labels[static_cast<std::size_t>(label)].duration;
      const std::int64_t length = d.min + static_cast<std::int64_t>(rng.discrete(d.pmf));
      // The last segment is kept whole (it may end after T): every duration stays in its support.
      r.intervals.push_back({label, 0, static_cast<int>(s), time, time + length, {}});
      time += length;
      if (time >= T) break;
      const std::size_t next =
          rng.discrete(std::span<const double>(st.transitions).subspan(current * (n + 1), n + 1));
      if (next == n) break;  // end: the stream stops
      current = next;
    }
  }
  instance_search search(t, r.intervals, opts.search_budget);
  for (std::size_t h = 1; h < t.levels.size(); ++h) {
    std::vector<int> below;
    for (std::size_t i = 0; i < r.intervals.size(); ++i)
      if (r.intervals[i].level == static_cast<int>(h) - 1) below.push_back(static_cast<int>(i));
    search.run(static_cast<int>(h), below, r);
  }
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

std::optional<std::int64_t> parse_sample_duration(std::string_view text, double dt,
                                                  std::string& error) {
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
    error = fmt::format(
        "'{}' is not a duration; write a number with a unit, e.g. 30s, 500ms or 100samples", text);
    return std::nullopt;
  }
  if (!(dt > 0)) {
    error = "the tables have no valid dt";
    return std::nullopt;
  }
  double samples = 0;
  if (unit == "s")
    samples = value / dt;
  else if (unit == "ms")
    samples = value * 1e-3 / dt;
  else if (unit == "samples") {
    if (value != std::floor(value)) {
      error = fmt::format("'{}' is not a whole number of samples", text);
      return std::nullopt;
    }
    samples = value;
  } else {
    error = unit.empty()
                ? fmt::format("the duration '{}' needs a unit: s, ms or samples (e.g. {}s)", text,
                              number)
                : fmt::format("unknown unit '{}' in '{}'; use s, ms or samples", unit, text);
    return std::nullopt;
  }
  const double rounded = std::round(samples);
  if (!(rounded >= 1)) {
    error = fmt::format("the duration '{}' is shorter than one sample (dt = {} s)", text, dt);
    return std::nullopt;
  }
  if (rounded > static_cast<double>(max_sample_duration)) {
    error = fmt::format("the duration '{}' is {} samples; at most {} are supported", text, rounded,
                        max_sample_duration);
    return std::nullopt;
  }
  return static_cast<std::int64_t>(rounded);
}

}  // namespace maherp::runtime
