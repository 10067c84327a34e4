// The interface between evidence and the filter: anything that produces per-sample level-0 label
// scores (an evidence file, a neural predictor) implements evidence_source.
#pragma once

#include <cstdint>
#include <span>

namespace maherp::runtime {

// Anything that produces per-sample label scores (file, neural predictor) implements this.
class evidence_source {
 public:
  virtual ~evidence_source() = default;
  // Writes lambda_t(l) for every level-0 label into out (size tables.label_count()); false when
  // there is no sample t.
  virtual bool evidence_at(std::int64_t t, std::span<double> out) = 0;
};

}  // namespace maherp::runtime
