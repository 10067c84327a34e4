// The intervals file (`maherp.intervals`, versions 1 and 2): what `sample` and the filter write
// and `render` draws. Structs, a validating JSON reader and a deterministic writer.
//
// The format, every field and every rule the reader enforces, is documented in docs/intervals.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/result.hpp"

namespace maherp::runtime {

inline constexpr std::string_view intervals_format_name = "maherp.intervals";
inline constexpr int intervals_format_version = 1;
// Version 2: belief blocks, one per stream or per level (`beliefs::level`); the writer uses it
// when a block has a level or there are several blocks, and the reader accepts both.
inline constexpr int intervals_format_version_2 = 2;

// Reserved belief columns (names no task label can have): a stream block's probability that the
// stream has ended, and a level block's probability that no composite of the level is active.
inline constexpr std::string_view beliefs_ended_column = "(ended)";
inline constexpr std::string_view beliefs_none_column = "(none)";

// Largest sample index the reader accepts for `start`/`end` (2^40: about 350 years at 1 kHz), so
// that every sample index, difference and `index * dt` stays exact in int64 and double.
inline constexpr std::int64_t intervals_max_sample = std::int64_t{1} << 40;

// Largest `level` the reader accepts (far above any task's hierarchy).
inline constexpr std::int64_t intervals_max_level = 1000;

// Tolerance on |sum(row) - 1| for a beliefs row. Loose enough for hand-written three-decimal rows
// such as [0.333, 0.333, 0.334], tight enough to catch an unnormalised row.
inline constexpr double beliefs_row_sum_tolerance = 1e-3;

// One labelled interval on the half-open sample range [start, end).
struct interval {
  std::string label;
  int level = 0;
  std::optional<std::string> stream;  // none for a composite (JSON null or absent)
  std::int64_t start = 0;             // first sample
  std::int64_t end = 0;               // one past the last sample; end > start
  double confidence = 1.0;            // in [0, 1]; 1 when absent from the file

  friend bool operator==(const interval&, const interval&) = default;
};

// A named sequence of intervals, e.g. "truth" or "inferred".
struct track {
  std::string name;
  std::vector<interval> intervals;

  friend bool operator==(const track&, const track&) = default;
};

// The per-sample label belief of one track (optionally of one stream of it): row r is the
// distribution over `labels` at sample `start + r`.
struct beliefs {
  std::string track;
  std::optional<std::string> stream;  // which stream the belief is over; none = all
  std::vector<std::string> labels;
  std::int64_t start = 0;
  std::vector<double> values;  // row-major, rows() × labels.size()
  std::optional<int> level;     // version 2: a block over the composites of this level

  std::size_t rows() const { return labels.empty() ? 0 : values.size() / labels.size(); }
  double at(std::size_t row, std::size_t column) const {
    return values[row * labels.size() + column];
  }
  std::int64_t end() const { return start + static_cast<std::int64_t>(rows()); }

  friend bool operator==(const beliefs&, const beliefs&) = default;
};

struct intervals_file {
  std::string task;
  double dt = 0.0;  // seconds per sample, > 0
  // Extension: every label name in the model's index order; when present it fixes each label's
  // colour index (see label_order) and every interval and belief label must be one of them.
  std::optional<std::vector<std::string>> labels;
  std::vector<track> tracks;
  // The spec's single `beliefs` object; a file may also hold an array of them (version 2: one
  // per stream and one per level >= 1).
  std::vector<beliefs> belief_sets;

  friend bool operator==(const intervals_file&, const intervals_file&) = default;
};

// The reader stops collecting after this many problems (and says so in one last problem).
inline constexpr std::size_t intervals_max_problems = 50;

// Parses and validates JSON text. Never throws on bad input and reports every problem it finds
// (up to intervals_max_problems), each located by a JSON pointer such as
// "/tracks/0/intervals/3/end" (empty for the whole document).
result<intervals_file> parse_intervals(std::string_view json_text);

// Reads a file and parses it; an unreadable file gives io_error.
result<intervals_file> read_intervals_file(const std::filesystem::path& path);

// The semantic rules alone (end > start, confidence in [0,1], unique track names, beliefs sizes,
// row sums and labels, ...) for a file built in memory, e.g. by the sampler before writing it.
std::vector<problem> validate_intervals(const intervals_file& file);

// Deterministic JSON text: fixed key order, one interval and one beliefs row per line, numbers
// in their shortest round-trip form, "\n" line ends and a final newline. parse_intervals of the
// result gives back an equal file (for a file that validates). `confidence` is always written.
std::string write_intervals(const intervals_file& file);

// The colour index order of labels: `file.labels` when present, otherwise every label in order of
// first appearance (tracks in file order, their intervals in file order, then the belief labels).
std::vector<std::string> label_order(const intervals_file& file);

}  // namespace maherp::runtime
