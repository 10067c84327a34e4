// What `maherp explain` shows, decided by the compiler: per composite, the relations after
// propagation, what propagation implied, and one witness scenario with the labels it takes.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/compiler/allen/relation.hpp"
#include "maherp/compiler/model.hpp"
#include "maherp/grammar/source.hpp"

namespace maherp::compiler {

struct explained_slot {
  std::string name;
  std::vector<std::string> labels;  // its alternatives, in the order written
};

// A pair whose relation after propagation is strictly smaller than what was written.
struct explained_implication {
  std::size_t from = 0;  // slot indices, from < to
  std::size_t to = 0;
  allen::relation written;
  allen::relation closed;
};

// One slot of the witness scenario: the label it takes and its half-open sample range.
struct witness_interval {
  std::string slot;
  std::string label;  // the first alternative whose duration support holds end - start
  long start = 0;
  long end = 0;
};

// Between consecutive witness slots i and i + 1: the basic relation the scenario shows, and the
// relations propagation allows between them.
struct witness_relation {
  allen::basic scenario = allen::basic::before;
  allen::relation allowed;
};

struct composite_explanation {
  std::string name;
  int level = 1;
  bool consistent = false;  // decided consistent; false when not decided
  std::vector<explained_slot> slots;
  // Row-major slots × slots after path consistency (row to column); empty when not decided.
  std::vector<allen::relation> relations;
  std::vector<explained_implication> implied;       // in pair order
  std::vector<witness_interval> witness;            // one per slot; empty when not decided
  std::vector<witness_relation> witness_relations;  // witness.size() - 1 entries
  long hull_min = 0;                                // samples
  std::optional<long> hull_max;                     // samples; none when unbounded

  allen::relation at(std::size_t i, std::size_t j) const { return relations[i * slots.size() + j]; }
};

struct explanation {
  std::string task;
  double dt = 0;  // seconds per sample
  std::vector<composite_explanation> composites;
};

// The explanation of a checked model: every composite, or only the one named `only` when it is
// not empty. Either the explanation or a sentence saying why not ("task 'handover' has no
// composite 'x' (composites: give, take)").
struct explain_result {
  std::optional<explanation> value;
  std::string error;
};
explain_result explain(const model& m, const grammar::source_file& src, std::string_view only = {});

}  // namespace maherp::compiler
