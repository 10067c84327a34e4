// The runtime tables: everything the filter, the predictors and the sampler need from a compiled
// task, as plain structs indexed by label, stream, level and composite (no AST, no names to
// resolve).
//
// Produced by the compiler's lowering (compiler/lower.hpp), written and read as JSON
// (`maherp.tables`, version 1; tables_json.hpp). Every field is documented in docs/tables.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/allen/relation.hpp"

namespace maherp::runtime {

inline constexpr std::string_view tables_format_name = "maherp.tables";
inline constexpr int tables_format_version = 1;

// Allen relations as 13-bit masks, bit k = basic relation k, numbered as in the interfaces spec:
//   0 before  1 meets  2 overlaps  3 starts  4 during  5 finishes  6 equals
//   7 after   8 met_by 9 overlapped_by 10 started_by 11 contains 12 finished_by
// The algebra is the base library's (maherp/allen/relation.hpp); these are its names here.
using relation_mask = allen::mask;
inline constexpr relation_mask all_relations = allen::all_mask;
inline constexpr int relation_count = allen::basic_count;
inline constexpr relation_mask equals_mask = allen::equals_mask;

// converse(r) = { b' : b in r } where i b j iff j b' i.
using allen::converse_mask;

// The basic relation (0..12) between [s1, e1) and [s2, e2) (s1 < e1, s2 < e2), decided on the
// continuous endpoints as in section 1 of the language spec: consecutive segments meet.
using allen::basic_relation_between;

// The name of basic relation k ("before", ..., "finished_by"; "?" for other k).
using allen::relation_name;

// A discretised duration distribution over whole samples d in [min, max]; every vector has
// max - min + 1 entries, entry k for d = min + k.
struct duration_table {
  int min = 1;
  int max = 1;
  std::vector<double> pmf;       // p(d), sums to 1
  std::vector<double> survival;  // S(d) = P(D >= d) = sum_{k >= d} p(k); S(min) = 1 up to rounding
  std::vector<double> hazard;    // h(d) = p(d) / S(d), 1 where S(d) = 0; h(max) = 1 exactly
  // Natural logs of the three above (-infinity for 0). Not stored in JSON: the loader derives them.
  std::vector<double> log_pmf;
  std::vector<double> log_survival;
  std::vector<double> log_hazard;

  std::size_t size() const { return pmf.size(); }
  friend bool operator==(const duration_table&, const duration_table&) = default;
};

// Fills survival, hazard and the logs from pmf (min, max and pmf already set). The survival is
// the suffix sum, so S(d) >= p(d) holds in floating point and every hazard lies in [0, 1].
void derive_duration(duration_table& d);
// Only the logs, from pmf, survival and hazard (what the loader does after reading them).
void derive_duration_logs(duration_table& d);

struct label_table {
  std::string name;
  int level = 0;
  int stream = -1;     // level-0 labels: index into tables::streams; -1 for a composite
  int composite = -1;  // composites: index into tables::composites; -1 for a level-0 label
  duration_table duration;

  friend bool operator==(const label_table&, const label_table&) = default;
};

// One parallel chain of level-0 segments and its semi-Markov transitions.
struct stream_table {
  std::string name;
  std::vector<int> labels;      // label indices, in the order of `initial` and of the rows
  std::vector<double> initial;  // over `labels`
  // Row-major labels.size() × (labels.size() + 1): row i is p(next | labels[i]); the last column
  // is `end` (the stream stops).
  std::vector<double> transitions;

  std::size_t columns() const { return labels.size() + 1; }
  double transition(std::size_t from, std::size_t to) const {
    return transitions[from * columns() + to];
  }
  double end_probability(std::size_t from) const {
    return transitions[from * columns() + labels.size()];
  }
  friend bool operator==(const stream_table&, const stream_table&) = default;
};

// A rule over a pair of labels with the relations it allows from `a` to `b` and its confidence
// (1 for a hard rule; a soft rule gives psi = c inside, 1 - c outside).
struct pair_rule {
  int a = 0;
  int b = 0;
  relation_mask relations = all_relations;
  double confidence = 1.0;

  friend bool operator==(const pair_rule&, const pair_rule&) = default;
};

struct level_table {
  int index = 0;
  std::string name;
  std::vector<int> labels;  // label indices on this level, in index order
  // The composition table M^h of this level: rules over labels of level h - 1, as written
  // (oriented from a to b), in declaration order. Empty for level 0.
  std::vector<pair_rule> composition;

  friend bool operator==(const level_table&, const level_table&) = default;
};

struct slot_table {
  std::string name;
  std::vector<int> labels;  // alternatives: label indices of the level below

  friend bool operator==(const slot_table&, const slot_table&) = default;
};

// Where a composite's hull bounds come from: the consistency pass's extreme hulls of consistent
// scenarios ("network"), the composite's `duration within` ("within"), or, without either, its
// slots' longest durations back to back ("slots").
enum class hull_source { network, within, slots };

struct composite_table {
  std::string name;
  int level = 1;
  int label = -1;  // index into tables::labels
  std::vector<slot_table> slots;
  // Row-major S × S: relations[i * S + j] holds from slot i to slot j; the diagonal is `equals`
  // and relations[j * S + i] = converse(relations[i * S + j]).
  std::vector<relation_mask> relations;
  // Whether `relations` is the path-consistent closure (true) or only the intersection of what
  // constrains each pair (false).
  bool closed = false;
  // Bounds on the hull (earliest child start to latest child end), in samples.
  int duration_min = 1;
  int duration_max = 1;
  hull_source duration_source = hull_source::slots;

  std::size_t slot_count() const { return slots.size(); }
  relation_mask relation(std::size_t i, std::size_t j) const {
    return relations[i * slots.size() + j];
  }
  friend bool operator==(const composite_table&, const composite_table&) = default;
};

struct admissible_table {
  // Row-major L × L hard masks A(i, j); masks[j * L + i] = converse(masks[i * L + j]).
  std::vector<relation_mask> masks;
  // Pairs whose deciding admissible rule is soft, one per unordered pair (a <= b), sorted by
  // (a, b); the relations are from a to b. Pairs not listed have no soft weight (psi is 1 or 0).
  std::vector<pair_rule> soft;

  friend bool operator==(const admissible_table&, const admissible_table&) = default;
};

enum class predictor_kind { motion, classifier };

struct predictor_table {
  predictor_kind kind = predictor_kind::motion;
  std::string path;          // resolved relative to the task file's folder
  std::string written_path;  // as written in the task
  std::vector<int> labels;
  int window = 0;   // samples; 0 when not given
  int horizon = 0;  // samples; 0 when not given

  friend bool operator==(const predictor_table&, const predictor_table&) = default;
};

struct channel_table {
  std::string name;
  std::string unit;  // empty when the task gives none

  friend bool operator==(const channel_table&, const channel_table&) = default;
};

struct tables {
  std::string task;
  double dt = 0;            // seconds per sample
  std::string source_file;  // the task file's path as given to the compiler
  std::string source_hash;  // FNV-1a 64 of the task file's bytes, 16 lower-case hex digits
  std::vector<channel_table> channels;
  std::vector<stream_table> streams;
  std::vector<level_table> levels;
  std::vector<label_table> labels;
  admissible_table admissible;
  std::vector<composite_table> composites;
  std::vector<predictor_table> predictors;

  std::size_t label_count() const { return labels.size(); }
  relation_mask admissible_mask(std::size_t a, std::size_t b) const {
    return admissible.masks[a * labels.size() + b];
  }
  // The soft rule deciding the pair (a, b), oriented from a to b; nullopt when none.
  std::optional<pair_rule> soft_rule(int a, int b) const;
  // psi(a, b, relation k): the plausibility factor of the model (1/0 for hard, c / 1 - c soft).
  double plausibility(int a, int b, int k) const;
  std::optional<int> find_label(std::string_view name) const;

  friend bool operator==(const tables&, const tables&) = default;
};

// FNV-1a 64 (offset basis 0xcbf29ce484222325, prime 0x100000001b3) of the bytes, as 16 lower-case
// hex digits.
std::string fnv1a64_hex(std::string_view bytes);

}  // namespace maherp::runtime
