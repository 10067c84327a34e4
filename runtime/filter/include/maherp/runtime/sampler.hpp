// Sampling timelines from compiled tables: level-0 segments from the joint prior of docs/filter.md
// (the streams' semi-Markov chains reweighted by the Allen plausibility factor and renormalised at
// every sample), then the composite instances (every level) that the drawn segments form.
//
// Everything is reproducible: a fixed, portable generator (xoshiro256** seeded by splitmix64) and
// our own uniform and discrete draws, so the same seed gives the same timeline on every platform
// and standard library. The search for composite instances is described in docs/tables.md.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/intervals.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {

// splitmix64 (Steele, Lea, Flood 2014): one step of the seeding sequence.
std::uint64_t splitmix64(std::uint64_t& state);

// A seeded splitmix64 stream, identical on every platform (the data writer's noise and splits,
// the evaluation's chain of reaches).
struct splitmix64_stream {
  std::uint64_t state;
  std::uint64_t next() { return splitmix64(state); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

// xoshiro256** 1.0 (Blackman, Vigna 2018), its state filled from the seed by splitmix64.
class random_source {
 public:
  explicit random_source(std::uint64_t seed);
  std::uint64_t next();
  // Uniform on [0, 1): the top 53 bits of next() times 2^-53.
  double uniform();
  // Index k with probability weights[k] / sum(weights), by the inverse CDF (a scan of the
  // running sum); a zero weight is never drawn. Requires a positive sum.
  std::size_t discrete(std::span<const double> weights);

 private:
  std::uint64_t s_[4];
};

// The largest duration `sample` accepts, in samples (bounds the output's size).
inline constexpr std::int64_t max_sample_duration = 10'000'000;

struct sample_options {
  std::uint64_t seed = 0;
  std::int64_t duration = 0;  // T in samples: streams are drawn until a segment reaches T, or `end`
  // Search steps (partial slot assignments and candidate intervals looked at) allowed per
  // composite, anchor interval and anchor slot; an instance that needs more is not found. Bounds
  // the cost of the search.
  std::uint64_t search_budget = 20000;
  // Draws that reach a dead end (no event the hard rules allow) are redrawn at most this often;
  // then sampling fails with sample_result::failure.
  std::uint64_t max_rejections = 1000;
};

struct sampled_interval {
  int label = 0;
  int level = 0;
  int stream = -1;  // level-0 segments only
  std::int64_t start = 0;
  std::int64_t end = 0;       // exclusive
  std::vector<int> children;  // composites: indices into sample_result::intervals, by slot
};

struct sample_result {
  // Level-0 segments stream by stream in time order, then the composite instances level by
  // level in the order they were found (by their earliest child).
  std::vector<sampled_interval> intervals;
  std::uint64_t search_nodes = 0;      // over the whole composite search
  std::uint64_t budget_exhausted = 0;  // searches cut off by the budget
  std::uint64_t rejections = 0;        // draws redrawn because they reached a dead end
  // Set (and `intervals` empty) when no timeline could be drawn: why, in a sentence.
  std::string failure;
};

// Draws one timeline. Tables must be valid (as load_tables or lowering returns them). Never
// throws on a model without timelines: sets `failure` instead.
sample_result sample_timeline(const tables& t, const sample_options& opts);

// Appends to r.intervals the composite instances (every level) that its level-0 segments form,
// by the search of docs/tables.md ("Composite instances"), and adds to r's search counters.
void find_composite_instances(const tables& t, sample_result& r, std::uint64_t search_budget);

// Whether intervals assigned to slots i and j of composite c (labels li, lj) may stand in basic
// relation k: the composite's relation matrix, the hard admissible mask and the hard composition
// rules of the composite's level all allow it.
bool instance_pair_allowed(const tables& t, const composite_table& c, std::size_t i, std::size_t j,
                           int li, int lj, int k);

// The timeline as an intervals file: one track ("sampled"), the model's label names in index order.
intervals_file to_intervals_file(const tables& t, const sample_result& r,
                                 std::string track = "sampled");

// Reads a duration with a unit ("30s", "30 s", "500ms", "1.5 s", "100samples") as whole samples
// (seconds rounded to the nearest sample). A problem saying why when malformed or out of range.
result<std::int64_t> parse_sample_duration(std::string_view text, double dt);

}  // namespace maherp::runtime
