// The evidence file (`maherp.evidence`, version 1): per-sample natural-log likelihoods of every
// level-0 label, as CSV. A validating reader with located errors, a deterministic writer, an
// evidence source over a file read into memory and the parameters of the synthetic noise model.
// The format is documented in docs/filter.md; synthetic evidence itself is in evidence.hpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/evidence_source.hpp"
#include "maherp/runtime/result.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {

inline constexpr std::string_view evidence_format_name = "maherp.evidence";
inline constexpr int evidence_format_version = 1;

// The reader stops collecting after this many problems (and says so in one last problem).
inline constexpr std::size_t evidence_max_problems = 50;
// The most samples a file may hold (bounds memory: rows × labels doubles).
inline constexpr std::int64_t evidence_max_samples = 100'000'000;

// Evidence in memory: row t holds lambda_t(l) for every label index l of the tables (level-0
// labels from the file, composites' entries 0 and ignored by every consumer).
struct evidence_table {
  std::size_t label_count = 0;
  std::vector<double> values;  // row-major, samples() × label_count

  std::int64_t samples() const {
    return label_count == 0 ? 0 : static_cast<std::int64_t>(values.size() / label_count);
  }
  std::span<const double> row(std::int64_t t) const {
    return std::span<const double>(values).subspan(static_cast<std::size_t>(t) * label_count,
                                                   label_count);
  }
  std::span<double> row(std::int64_t t) {
    return std::span<double>(values).subspan(static_cast<std::size_t>(t) * label_count,
                                             label_count);
  }
  friend bool operator==(const evidence_table&, const evidence_table&) = default;
};

// Parses CSV text against the tables' labels. Never throws on bad input; collects every problem
// (up to evidence_max_problems) with its 1-based line and byte column (0 for the whole file or
// line; format_problem prints "PATH:LINE:COLUMN: reason"). Accepts "\n" and "\r\n" line ends, an
// optional UTF-8 byte-order mark and an optional final newline.
result<evidence_table> parse_evidence(std::string_view csv, const tables& t);
result<evidence_table> read_evidence_file(const std::filesystem::path& path, const tables& t);

// Deterministic CSV: header `t` then the level-0 labels in table index order, one row per
// sample, numbers in their shortest round-trip form, `-inf` for impossible, "\n" line ends.
// parse_evidence of the result gives back an equal table for evidence without NaN or +inf.
std::string write_evidence(const tables& t, const evidence_table& e);

// An evidence source over evidence in memory (e.g. a file read with read_evidence_file).
class evidence_table_source final : public evidence_source {
 public:
  explicit evidence_table_source(evidence_table e) : e_(std::move(e)) {}
  bool evidence_at(std::int64_t t, std::span<double> out) override;
  const evidence_table& table() const { return e_; }

 private:
  evidence_table e_;
};

// The noise model of synthetic evidence (docs/filter.md, "Synthetic evidence"). Per sample and
// stream, each of the stream's labels and `end` gets a score: 0 for the true one (the label of
// the truth's segment, or `end` once the stream has ended), -margin for the others, plus sd times
// a standard normal draw; lambda_t(l) = score(l) - score(end), since an ended stream contributes 0
// to the model's likelihood. Recognition degrades smoothly as margin / sd falls.
struct evidence_noise {
  double margin = 2.0;
  double sd = 1.0;
};

// Reads "margin=M,sd=S" (either key may be left out; defaults above); M and S finite, >= 0.
result<evidence_noise> parse_evidence_noise(std::string_view spec);

}  // namespace maherp::runtime
