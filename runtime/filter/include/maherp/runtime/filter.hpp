// The on-line recursive filter of MA-HERP: beliefs over level-0 labels and run lengths of every
// stream (explicit-duration semi-Markov chains coupled by the Allen plausibility factor psi),
// composite beliefs, recognition (semi-Markov Viterbi, smoothing) and prediction.
//
// The model it computes is stated in docs/filter.md. Built from `tables` alone; `step` allocates
// nothing after construction.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/evidence_source.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {

enum class filter_mode { automatic, exact, factorised };

// "automatic", "exact" or "factorised".
std::string_view filter_mode_name(filter_mode m);

// The mode a user names: "exact", "factorised" (or "factorized"), "auto" (or "automatic");
// empty for any other name. Every front end (the CLI's --mode, Python's mode=) parses with it.
inline std::optional<filter_mode> parse_filter_mode(std::string_view name) {
  if (name == "exact") return filter_mode::exact;
  if (name == "factorised" || name == "factorized") return filter_mode::factorised;
  if (name == "auto" || name == "automatic") return filter_mode::automatic;
  return std::nullopt;
}

// The names parse_filter_mode accepts, as a message lists them (the spelling variants aside).
inline constexpr std::string_view filter_mode_choices = "exact, factorised or auto";

struct filter_options {
  filter_mode mode = filter_mode::automatic;
  // Product states (product over streams of (sum over the stream's labels of max duration) + 1)
  // allowed in automatic or exact mode; above it the filter runs factorised (with a note).
  std::size_t exact_state_limit = 200000;
  int lag = 0;             // fixed lag for on-line MAP segments (0: only at the end)
  std::uint64_t seed = 0;  // for any Monte Carlo estimate (composite beliefs), reproducible
  // Samples of evidence kept (allocated in the constructor) for recognition and smoothing over
  // what was stepped; samples past it are filtered but not recorded (a note says so).
  std::int64_t history = 1 << 16;
  // Posterior samples (forward filtering, backward sampling) for composite beliefs that have no
  // exact form; see docs/filter.md.
  int composite_samples = 200;
  // One stream: keep the filtered belief every ceil(sqrt(history)) samples (about
  // sqrt(history) x states doubles, allocated in the constructor), so that smoothing and the
  // confidences of map_segmentation skip one of their forward passes.
  bool smoothing_checkpoints = false;
};

// Per-sample evidence: one natural-log likelihood per level-0 label, indexed by *table label
// index* (composites' entries ignored), -inf allowed, NaN/+inf rejected by the reader.
struct evidence_view {
  std::span<const double> log_likelihood;
};

// Where the evidence contradicted the model: the sample, the stream whose evidence had no mass
// under its predicted belief (-1: only the streams' combination had none, in exact mode, or a
// malformed row), and whether the row held NaN or +inf.
struct contradiction {
  std::int64_t sample = 0;
  int stream = -1;
  bool malformed = false;
};

namespace filter_detail {
struct engine;
}

class filter {
 public:
  explicit filter(const tables& t, const filter_options& o = {});  // allocates everything here
  ~filter();
  filter(filter&&) noexcept;
  filter& operator=(filter&&) noexcept;
  filter(const filter&) = delete;
  filter& operator=(const filter&) = delete;

  filter_mode mode() const;                // exact or factorised: what runs
  std::vector<std::string> notes() const;  // e.g. "exact mode too large: factorised"
  const tables& model() const;
  const filter_options& options() const;
  void reset();
  // Consumes sample t = samples_seen(); returns false when the evidence contradicted the model at
  // this sample (the documented recovery ran); never throws on -inf; allocation-free.
  // log_likelihoods has tables.label_count() entries (composite entries ignored); another size
  // throws std::invalid_argument. a row with NaN or +inf is a
  // contradiction whose evidence is ignored (every label scored 0).
  bool step(std::span<const double> log_likelihoods);
  // Pulls sample samples_seen() from the source and steps; false when the source has no sample.
  bool step(evidence_source& source);
  std::int64_t samples_seen() const;

  // After each step, views valid until the next step:
  // over the stream's labels (table order of stream_table::labels); sums to 1 - P(ended)
  std::span<const double> label_posterior(int stream) const;
  // index r-1 for r = 1..Dmax of the stream (Dmax: the largest max duration of its labels)
  std::span<const double> run_length_posterior(int stream) const;
  double end_now_probability(int stream) const;  // P(the current segment ends at this sample)
  double stream_ended_probability(int stream) const;
  // P(sample t lies in the hull of an instance of each composite of the level), over the level's
  // labels (level_table::labels); level >= 1.
  std::span<const double> composite_active(int level) const;
  // Most probable start of the active instance of composite (index into tables::composites), -1
  // if none is active with positive probability.
  std::int64_t composite_start(int composite) const;
  // P(sample t lies in the hull of an instance of each composite of the level in the completed
  // timeline | X_0:t): the instances in progress count, their open segments' futures drawn from
  // the chain's continuation of the filtered state (docs/filter.md, "Composite beliefs").
  // Exact for single-slot composites over level-0 labels; the others by Monte Carlo (posterior
  // samples of the past, rollouts of the chain's future; NaN where that is off).
  std::span<const double> composite_projected(int level) const;
  // Standard error of composite_projected for each label of the level (0 where it is exact).
  std::span<const double> composite_projected_error(int level) const;
  // Fixed-lag smoothing, with filter_options::lag = k > 0: P(label of the stream at sample
  // samples_seen() - 1 - k | X_0:t) over the stream's labels (table order of
  // stream_table::labels) plus a last entry `ended`; exact in exact mode, under each stream's own
  // chain for the last k samples in factorised mode (docs/filter.md). Empty before k + 1
  // samples, with lag 0, or when it would keep too much (notes() says so). Allocation-free.
  std::span<const double> fixed_lag_posterior(int stream) const;
  // Whether fixed_lag_labels is advanced with every step (then a call traces back at most `lag`
  // samples); false with lag 0, past the recorded history, or where the exact product Viterbi's
  // back-pointers would not fit (then each call reruns the Viterbi over the record).
  bool fixed_lag_online() const;
  // Standard error of composite_active for each label of the level (0 where it is exact).
  std::span<const double> composite_active_error(int level) const;
  double log_evidence() const;                           // log p(X_1:t)
  // log p(X_t | X_0:t-1): the last step's normaliser, corrected for the prior's survival
  // (log_evidence() is the sum of these). Approximate in factorised mode (docs/filter.md).
  double last_log_normaliser() const;
  // log Z_t, the prior's probability of no dead end up to t (exact mode: a zero-evidence
  // recursion; factorised mode: its mean-field approximation; 0 where no dead end is possible).
  double log_survival() const;
  std::span<const std::int64_t> contradictions() const;  // samples where recovery ran
  // The same, located per stream (a sample can have one entry per stream); at most 4096.
  std::span<const contradiction> contradiction_notes() const;
  // Product states of exact mode for these tables (what exact_state_limit is compared with).
  std::size_t product_state_count() const;

  // The recorded evidence (samples 0 .. recorded()-1), row t has label_count() entries.
  std::int64_t recorded() const;
  std::span<const double> recorded_evidence(std::int64_t t) const;

  // Access for the recognition and prediction functions below.
  const filter_detail::engine& detail() const { return *engine_; }

 private:
  std::unique_ptr<filter_detail::engine> engine_;
};

// Recognition: MAP segmentation (semi-Markov Viterbi in log space) over everything stepped so
// far; level-0 segments of every stream plus the composite instances they form, with confidences
// (posterior marginal of each segment where available, else documented).
struct recognised_interval {
  int label;
  int level;
  int stream;               // -1 for composites
  std::int64_t start, end;  // half-open, samples
  double confidence;
};
// With confidences = false the smoothing pass is skipped and every confidence is -1 (the
// smoothing costs about three forward passes over the record).
std::vector<recognised_interval> map_segmentation(const filter& f, bool confidences = true);

// On-line recognition with the fixed lag of filter_options::lag: the MAP label of every stream
// at sample samples_seen() - 1 - lag given the evidence so far (one entry per stream: table label
// index, -1 when ended or not yet available).
std::vector<int> fixed_lag_labels(const filter& f);

// Smoothed marginals over what was recorded: for each stream, row t over the stream's labels plus
// a last column `ended`, P(label at t | X_1:T). Row-major T × (labels + 1).
struct smoothed_marginals {
  std::vector<std::vector<double>> streams;
  std::int64_t samples = 0;
};
smoothed_marginals smooth(const filter& f);

// Prediction from the current belief: per stream the remaining-duration pmf of the current
// segment, the next-label distribution, and the most probable intervals over a horizon.
struct stream_prediction {
  // remaining[k] = P(the current segment's last sample is t + k | X_1:t), k = 0..Dmax-1
  // (conditioned on the stream being active).
  std::vector<double> remaining;
  std::vector<double>
      next_label;  // over stream labels + end (conditioned on the stream being active)
};
struct prediction {
  std::vector<stream_prediction> streams;
  std::vector<recognised_interval> intervals;  // over [t + 1, t + horizon], level 0 per stream
};
prediction predict(const filter& f, std::int64_t horizon);

}  // namespace maherp::runtime
