// Runs the filter over evidence in memory and gathers what `maherp filter` writes: the MAP
// segmentation (`inferred`), the prediction after the last sample (`predicted`) and the belief
// blocks of every stream and level, as a version-2 intervals file.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/evidence.hpp"
#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/intervals.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {

// The track of per-sample fixed-lag labels (with filter_options::lag > 0).
inline constexpr std::string_view fixed_lag_track = "fixed-lag";

// One recognised interval in the intervals format: names from the tables, the confidence clamped
// to [0, 1] (0 when not computed: map_segmentation gives -1 then).
interval to_interval(const tables& t, const recognised_interval& r);

struct recognition_options {
  filter_options filter;    // `history` is raised to the evidence's length
  std::int64_t horizon = 0;  // samples the `predicted` track reaches past the last sample
  bool smooth = false;       // stream blocks from smoothed marginals instead of filtered ones
};

struct recognition_result {
  intervals_file file;  // tracks `inferred` and `predicted`; beliefs of track `inferred`
  filter_mode mode = filter_mode::exact;
  std::vector<std::string> notes;           // the filter's, then ours (e.g. a block left out)
  std::vector<std::int64_t> contradictions;  // samples where the filter restarted
  std::vector<contradiction> contradiction_notes;  // the same, located per stream
  double log_evidence = 0;
  std::size_t inferred_count = 0, predicted_count = 0;
  std::size_t fixed_lag_count = 0;  // intervals of the `fixed-lag` track (lag > 0)
};

// Steps a filter built from `t` through every sample of `e`. Belief blocks: per stream its
// labels then "(ended)"; per level >= 1 its composites then "(none)", a row being the composites'
// active probabilities divided by their sum where it exceeds 1 (instances of several composites
// of a level may be active at once), "(none)" the rest. A level whose beliefs are not available
// (not finite) is left out with a note. Never writes NaN.
recognition_result run_recognition(const tables& t, const evidence_table& e,
                                   const recognition_options& o);

// The intervals file text of `file` (write_intervals) with the located contradictions in the
// extension field "x-contradictions" (fields beginning with "x-" are ignored by every intervals
// reader): one object per note, {"sample": t, "stream": name or null, "note": sentence}, in
// order; the field is absent when there is none.
std::string write_recognition(const tables& t, const intervals_file& file,
                              const std::vector<contradiction>& contradictions);

}  // namespace maherp::runtime
