// Internals of the filter shared by its sources: per-stream chain data, the product chain of
// exact mode (a sparse, time-homogeneous transition matrix) and the filter's engine state.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "maherp/runtime/filter.hpp"
#include "relations.hpp"

namespace maherp::runtime::filter_detail {

inline constexpr double neg_inf = -std::numeric_limits<double>::infinity();

// One stream's explicit-duration chain: local states (label position i, run length r) for
// r = 1..max_i, laid out label by label, then `ended` last.
struct stream_model {
  int stream = 0;
  std::vector<int> labels;          // table label indices
  std::vector<int> max_run;         // max_i
  std::vector<std::size_t> offset;  // local index of (i, r = 1)
  std::vector<double> hazard;       // per local state: h_i(r) (0 below min, 1 at max)
  std::vector<double> initial;      // over labels
  std::vector<double> transition;   // labels × (labels + 1), last column end
  std::vector<int> state_label;     // per local state: label position, -1 for ended
  std::vector<int> state_run;       // per local state: r, 0 for ended
  std::size_t states = 0;           // sum_i max_i + 1
  int max_duration = 1;             // max_i over labels
  std::size_t ended() const { return states - 1; }
  std::size_t label_count() const { return labels.size(); }
};

stream_model make_stream_model(const tables& t, int stream);

// The chain of the model over the product of some streams' local states (all streams in exact
// mode; one stream for per-stream recognition and prediction). Row x lists P(x -> y) for the
// successors y with positive weight (w(e) / W(x)); a dead end has an empty row.
struct product_chain {
  std::vector<const stream_model*> streams;
  std::vector<std::size_t> stride;  // x = sum_s j_s * stride_s
  std::size_t states = 0;
  std::vector<std::uint64_t> row;  // states + 1
  std::vector<std::uint32_t> col;
  std::vector<double> prob;
  std::vector<double> initial;  // over states (t = 0)
  bool has_dead_ends = false;
  std::size_t local(std::size_t x, std::size_t s) const {
    return (x / stride[s]) % streams[s]->states;
  }
};

// The level-0 segments of stream s of chain c along a state path whose first state is at sample
// `first` (a segment whose run is r there started r - 1 samples before): emit(label, start, end,
// open) for each, in order, open for the one still going at the path's end. A segment also ends
// before path index u where cut(u) (a restart of the path).
template <class Cut, class Emit>
void path_segments(const product_chain& c, std::size_t s, const std::vector<std::uint32_t>& path,
                   std::int64_t first, Cut cut, Emit emit) {
  const stream_model& m = *c.streams[s];
  const bool one = c.streams.size() == 1;  // local state = chain state (no divisions)
  const std::size_t span = path.size();
  std::int64_t start = -1;
  int label = -1;
  for (std::size_t u = 0; u <= span; ++u) {
    int li = -1, run = 0;
    if (u < span) {
      const std::size_t j = one ? path[u] : c.local(path[u], s);
      li = m.state_label[j];
      run = m.state_run[j];
    }
    const std::int64_t time = first + static_cast<std::int64_t>(u);
    const bool boundary = u == span || li < 0 || run == 1 || cut(u);
    if (boundary && label >= 0) {
      emit(label, start, time, u == span);
      label = -1;
    }
    if (u < span && li >= 0 && (boundary || label < 0)) {
      label = m.labels[static_cast<std::size_t>(li)];
      start = time - run + 1;
    }
  }
}

// Product states of these streams, saturating at SIZE_MAX.
std::size_t product_size(const std::vector<const stream_model*>& streams);
// Builds the chain; false (and `chain` untouched beyond reason) when it would exceed
// max_entries transitions.
bool build_product_chain(const tables& t, const std::vector<const stream_model*>& streams,
                         std::size_t max_entries, product_chain& chain);

// The Viterbi recursion over a chain's states in log space and unshifted (docs/filter.md,
// "Recognition"), one sample at a time: the off-line recognition runs it over the record, the
// fixed-lag recognition of exact mode with every step of the filter, so both find the same
// back-pointers and the same best state.
struct chain_viterbi {
  static constexpr std::uint32_t no_pointer = std::numeric_limits<std::uint32_t>::max();
  const product_chain* chain = nullptr;
  std::vector<double> delta, next;  // over states: delta_t after a step, scratch
  std::vector<double> ll;           // over states: the log-likelihood of the last sample
  std::vector<double> logp;         // per transition: log P(x -> y)
  std::vector<double> restart;      // over states: the restart after a contradiction (log)

  void setup(const product_chain& c);
  // delta_t from delta_{t-1} (t > 0) and the evidence row at t (one score per table label); bp
  // (one entry per state) receives each state's predecessor, no_pointer at t = 0 and where the
  // path restarted. Returns true when it restarted after a contradiction, with cut_pred the best
  // state at t - 1 (the path before the cut).
  bool step(std::int64_t t, const double* row, std::uint32_t* bp, std::uint32_t& cut_pred);
  // The best state of delta (the end of the MAP path so far).
  std::size_t best_state() const;
};

// The restart after a contradiction over a chain's states, as log weights: every active stream
// starts afresh from `initial`, ended streams stay ended (-inf where impossible).
void restart_log(const product_chain& c, std::vector<double>& out);

// The pairs psi decides between stream s's segment a (run r) and stream u's segment l' (run r'):
// the relations of each ending/continuing combination, per label pair (factorised mode).
struct cross_pair {
  // Continuing a, ending l': l' -> a is overlaps (r' > r), starts (=), during (r' < r).
  double c_over, c_starts, c_during;
  // Ending a: with l' going on: a overlaps (r > r'), starts (=), during (r < r') l'; with l'
  // ending too: finished_by, equals, finishes, times m (a meets l''s successor).
  double e_over, e_starts, e_during, e_fby, e_equals, e_fin, m;
  double meets_new;  // psi(l', a, meets): l' ending now and a new segment of label a
  bool trivial;
};

// The on-line Viterbi of one stream for fixed-lag recognition (per-stream mode, lag > 0).
struct fixed_lag_state {
  struct pointer {
    int label;          // label position; -1 none, -2 ended
    int run;            // run length at `time`
    std::int64_t time;  // the sample of the state pointed to
  };
  std::vector<double> log_g, log_q, log_psi, log_initial;
  std::vector<std::size_t> first_end;  // per label: the first r - 1 with q > 0
  std::vector<double> delta, next;     // over local states, relative to `best`
  std::vector<double> best_end;        // per label: best score of ending now
  std::vector<int> best_end_run;
  std::vector<pointer> bp;  // ring (lag + 1) x labels: predecessor of a segment starting then
  std::vector<std::int64_t> ended_since;  // ring: the sample the stream ended at on the best
  std::vector<pointer> ended_pred;        // path into `ended`, and the state before it
  double best = 0;
  pointer best_state{-1, 0, -1};
  // The piece since the last cut (contradiction): its first sample, and the end of the best path
  // before it (a piece whose evidence has no path leaves no segments, as off line).
  std::int64_t piece_start = 0;
  pointer piece_pred{-1, 0, -1};
};

// Per stream: the shift making the largest evidence factor 1 (labels' lambda, and 0 for `ended`
// when the stream may have ended); the factors are exp(lambda - shift).
inline double evidence_shift(const stream_model& m, std::span<const double> ll,
                             bool ended_possible) {
  double shift = ended_possible ? 0.0 : neg_inf;
  for (int l : m.labels) shift = std::max(shift, ll[static_cast<std::size_t>(l)]);
  return shift;
}

// Normalises v to sum 1 and adds the log of its sum to log_acc (-inf when it sums to 0).
inline void normalise(std::vector<double>& v, double& log_acc) {
  double s = 0;
  for (double x : v) s += x;
  if (s > 0) {
    log_acc += std::log(s);
    const double inv = 1 / s;
    for (double& x : v) x *= inv;
  } else {
    log_acc = neg_inf;
  }
}

struct engine;

// --- the forward of each mode (one chosen when the filter is built) --------------------------

// A chain's current belief: values[x] * scale is the normalised filtered probability of x.
struct belief_view {
  const double* values;
  double scale;
};

// The filter's recursion in one mode: it advances the belief by a sample and answers the reads
// that depend on how the belief is held.
struct forward_mode {
  forward_mode() = default;
  forward_mode(const forward_mode&) = delete;
  forward_mode& operator=(const forward_mode&) = delete;
  virtual ~forward_mode() = default;
  // Sample t (a malformed row already replaced by the neutral one): false on a contradiction.
  virtual bool step(engine& e, std::int64_t t, std::span<const double> ll) = 0;
  // post.marg and post.end_now from the current belief.
  virtual void marginals(engine& e) = 0;
  // post.label and post.ended.
  virtual void label_posteriors(engine& e) = 0;
  // The belief of chain k (the product chain; or stream k's own).
  virtual belief_view belief(const engine& e, std::size_t k) const = 0;
  // The filtered mass of stream s's local state j (the marginals current in exact mode).
  virtual double mass(const engine& e, std::size_t s, std::size_t j) const = 0;
};

// Exact mode over several streams: the forward on the product chain (filter_product.cpp).
struct product_mode final : forward_mode {
  product_chain chain;
  std::vector<double> alpha, next, z, znext;        // over chain.states; z: survival
  std::vector<std::vector<double>> local_evidence;  // per stream, over local states
  void setup(engine& e);
  bool step(engine& e, std::int64_t t, std::span<const double> ll) override;
  void marginals(engine& e) override;
  void label_posteriors(engine& e) override;
  belief_view belief(const engine& e, std::size_t k) const override;
  double mass(const engine& e, std::size_t s, std::size_t j) const override;
};

// One stream's explicit-duration kernel, shared by the per-stream modes and the passes that run
// on the stream's own chain (recognition, smoothing, composites).
struct stream_kernel {
  // p(n | i) psi(i, n, meets), labels x (labels + 1), the last column `end`.
  std::vector<double> psi_next;
  // Per local state: g = (1 - h) / W, q = h / W, W = (1 - h) + h c_i, with
  // c_i = sum_n p(n | i) psi(i, n, meets) + p(end | i).
  std::vector<double> g, q;
  std::vector<double> inv_c;  // per label 1 / c_i (0 where c_i = 0)
  // Per label: g = 1 at every run length below the longest (no hazard before it, as with a
  // fixed duration); the kernels then skip reading g, a x 1 being a.
  std::vector<char> unit_g;
  bool can_end = false;   // a positive `end` transition
  bool dead_end = false;  // some c_i = 0
};

// One stream's forward in the per-stream modes.
struct stream_forward {
  std::vector<double> alpha, next;  // over local states; alpha * scale is the normalised belief
  std::vector<double> z, znext;     // survival of the prior (where a dead end is possible)
  std::vector<double> f;            // per label: the evidence factor of the current step
  std::vector<double> label_mass;   // per label: mass of alpha
  std::vector<double> end_mass;     // per label: mass of ending segments
  double scale = 1;
};

// The modes on each stream's own chain: their marginals and reads (filter_stream.cpp).
struct stream_mode : forward_mode {
  void marginals(engine& e) override;
  void label_posteriors(engine& e) override;
  belief_view belief(const engine& e, std::size_t k) const override;
  double mass(const engine& e, std::size_t s, std::size_t j) const override;
};

// One stream: its own forward is the exact one, fused with the evidence at O(L D + L^2) a step.
struct single_stream_mode final : stream_mode {
  bool dead_ends = false;  // the survival Z_t is tracked (in the stream's z)
  bool step(engine& e, std::int64_t t, std::span<const double> ll) override;
  void label_posteriors(engine& e) override;
};

// Factorised mode's mean-field cross-stream factors (docs/filter.md, "Factorised mode"): per
// stream Xc, Xe over local states and Y over labels of new segments.
struct cross_factors {
  std::vector<std::vector<double>> cont, endw, newf;
  void setup(const std::vector<stream_model>& streams);
};

// Several streams, each filtered on its own chain with mean-field cross-stream psi.
struct factorised_mode final : stream_mode {
  cross_factors factors;
  // Prefix sums over r of continuing / ending mass per label: per stream labels x (Dmax + 2).
  std::vector<std::vector<double>> prefix_c, prefix_e;
  std::vector<std::vector<cross_pair>> pairs;  // [s * S + u]: L_s x L_u
  // The prior's survival by the same mean-field recursion with zero evidence (beliefs in the
  // streams' z), where a dead end is possible; its marginals and cross factors.
  struct survival_recursion {
    bool on = false;
    std::vector<std::vector<double>> marg;
    cross_factors factors;
  } survival;
  void setup(engine& e);
  bool step(engine& e, std::int64_t t, std::span<const double> ll) override;
  // The cross factors of every stream from the other streams' beliefs marg at t - 1.
  void compute_cross_factors(const engine& e, const std::vector<std::vector<double>>& marg,
                             cross_factors& out);
};

// --- the beliefs read after a step ------------------------------------------------------------

// Per stream, normalised; computed on first access after a step.
struct posteriors {
  std::vector<std::vector<double>> marg;   // over local states
  std::vector<std::vector<double>> label;  // over labels
  std::vector<std::vector<double>> run;    // over r - 1
  std::vector<double> end_now, ended;
  bool beliefs_dirty = true;  // label posteriors, P(ended), composites
  bool marg_dirty = true;     // marg, run, end_now
  void setup(const tables& t, const std::vector<stream_model>& streams);
};

// Composite beliefs: exact where a composite has one slot over level-0 labels (its active
// belief from the forward, its projection from v, u below), else by Monte Carlo.
struct composite_beliefs {
  std::vector<std::vector<double>> active, error;  // per level over its labels
  std::vector<std::int64_t> start;                 // per composite
  std::vector<int> exact;                          // per composite: 1 exact
  // Projected belief of single-slot composites (see setup_projection).
  struct projection {
    int stream = 0;
    std::vector<double> v, u;  // over the chain's states (per-stream mode: the stream's)
    std::vector<std::pair<std::size_t, std::size_t>> ranges;  // (offset, length) where v > 0
    bool dead_ends = false;                                   // u < 1 somewhere
    // v = 1 over every range: the dots skip reading it (a x 1 is a).
    bool unit_v = false;
  };
  std::vector<std::vector<projection>> projections;  // per composite
  std::vector<std::vector<double>> projected;        // per level over its labels
  // Standard error of projected (0 where exact).
  std::vector<std::vector<double>> projected_error;
  void setup(const tables& t);
  // The functions v, u (once, after the chains are built).
  void setup_projection(engine& e);
  // active and start of the exact composites from the current belief.
  void exact_active(engine& e);
  // projected from the current belief (NaN for the composites it does not cover).
  void project(engine& e);
};

// Composite beliefs by forward filtering, backward sampling over the last `window` samples
// (filter_composites.cpp).
struct composite_monte_carlo {
  bool on = false;
  std::int64_t window = 0;
  std::int64_t future = 0;    // samples rolled forward for the projected beliefs
  std::int64_t last_cut = 0;  // the last contradiction: backward sampling stops there
  // Per chain: window x states, slot t % window (single precision: sampling weights only).
  std::vector<std::vector<float>> ring;
  std::vector<std::vector<std::uint64_t>> pred_row;  // per chain: predecessors (transpose)
  std::vector<std::vector<std::uint32_t>> pred_col;
  std::vector<std::vector<double>> pred_prob;
  // Per-stream mode, per stream and label: S(d) = prod_{r<d} g(r) and the cumulative ending
  // mass C(d) = sum_{j<=d} S(j) q(j) c_l (index d = 0 .. max, C(0) = 0), so that the projection
  // draws a segment's final duration by one binary search instead of one draw per sample.
  std::vector<std::vector<std::vector<double>>> survival, cumulative_end;
  // The ring and transposed chains when some composite has no exact belief; a note when it
  // would need too much memory.
  void setup(engine& e);
  // After a step: the current beliefs into the ring.
  void record(engine& e);
  // comp.active / error / start and comp.projected / projected_error of the composites without
  // an exact form: backward-sampled past, forward rollouts for the projection, the instance
  // search on each.
  void estimate(engine& e);
};

// --- recognition on line ----------------------------------------------------------------------

// Fixed-lag recognition in the per-stream modes: each stream's on-line Viterbi (filter_lag.cpp).
struct fixed_lag_viterbi {
  bool on = false;
  std::size_t ring = 1;
  std::vector<fixed_lag_state> streams;
  void setup(engine& e);
  // One step at t (`restart`: the record is cut at t, as the off-line Viterbi cuts it).
  void advance(engine& e, std::int64_t t, std::span<const double> ll, bool restart);
  // The label of stream s at sample target on the MAP path over the evidence so far.
  int label(const engine& e, std::size_t s, std::int64_t target) const;
};

// Fixed-lag recognition in exact mode: the product chain's Viterbi advanced with every step,
// the back-pointers of the last lag + 1 samples in a ring, and where the path restarted the
// best state before the cut.
struct product_lag_viterbi {
  bool on = false;
  chain_viterbi viterbi;
  std::vector<std::uint32_t> bp;        // (lag + 1) x states
  std::vector<std::uint32_t> cut_pred;  // per slot: argmax delta at the sample before a cut
  void setup(engine& e);
  void advance(engine& e, std::int64_t t, std::span<const double> ll);
  // The state at target on the MAP path over the evidence up to the last step.
  std::size_t state(const engine& e, std::int64_t target) const;
};

// Fixed-lag smoothing (lag > 0), P(x_{t-lag} | X_0:t): per chain (the product chain, or each
// stream's own) a ring of the last lag + 1 normalised filtered beliefs, the evidence rows
// applied and where the forward restarted, and a backward pass over them on first access.
struct fixed_lag_smoothing {
  bool on = false, dirty = true, ready = false;
  std::vector<std::vector<double>> alpha;  // per chain: (lag + 1) x states
  std::vector<double> evidence;            // (lag + 1) x label_count
  std::vector<std::vector<char>> cut;      // per chain, per slot: 0, 1 restarted, 2 ignored
  std::vector<char> step_cut;              // per chain: what the last step did
  std::vector<std::vector<double>> beta, nb, post;  // per chain over states
  std::vector<std::vector<double>> lf;              // per stream over local states: evidence factor
  std::vector<std::vector<double>> label;           // per stream: labels + ended
  void setup(engine& e);
  // The forward of chain k restarted at this step (ignored: even the restart gave the evidence
  // no mass); the backward is cut there.
  void mark_cut(std::size_t k, bool ignored) {
    if (on) step_cut[k] = ignored ? 2 : 1;
  }
  // After a step: the current belief and the evidence into the rings.
  void record(engine& e, std::int64_t t, std::span<const double> ll);
  // P(label at t - lag | X_0:t) per stream into label (on first access).
  void compute(engine& e);
};

// --- the record --------------------------------------------------------------------------------

// The evidence recorded for recognition and smoothing: the first filter_options::history samples.
struct recognition_history {
  std::vector<double> values;  // history x label_count
  std::int64_t recorded = 0;
  void record(std::int64_t t, std::span<const double> ll);
};

// Smoothing checkpoints (one stream, filter_options::smoothing_checkpoints): the normalised
// belief at samples 0, K, 2K, ... (K = ceil(sqrt(history))), row-major.
struct smoothing_checkpoints {
  std::int64_t every = 0;  // K; 0 when off
  std::vector<double> values;
  void setup(engine& e);
  void record(engine& e, std::int64_t t);
};

// --- the engine --------------------------------------------------------------------------------

struct engine {
  engine() = default;
  engine(const engine&) = delete;
  engine& operator=(const engine&) = delete;

  const tables* t = nullptr;
  filter_options o;
  filter_mode mode = filter_mode::exact;
  bool product = false;  // exact mode on the product chain (else per-stream forwards)
  std::vector<std::string> notes;
  std::int64_t seen = 0;
  std::vector<stream_model> streams;

  // The modes; `forward` is the one chosen, the others stay empty.
  product_mode exact;
  single_stream_mode single;
  factorised_mode factorised;
  forward_mode* forward = nullptr;
  // Per-stream modes: each stream's kernel and forward.
  std::vector<stream_kernel> kernels;
  std::vector<stream_forward> per_stream;

  double log_evidence = 0;         // sum of log normalisers (joint with survival)
  double log_survival = 0;         // log Z_t
  double step_log_normaliser = 0;  // log p(X_t | X_0:t-1) of the last step
  std::vector<std::int64_t> contradictions;
  std::vector<contradiction> contradiction_log;  // where, per stream
  std::vector<double> scratch;                   // label_count
  std::vector<double> neutral;  // label_count zeros: the evidence of a malformed row
  // Per-stream chains for recognition and prediction outside product mode (built on first use).
  mutable std::vector<product_chain> stream_chains;

  posteriors post;
  composite_beliefs comp;
  composite_monte_carlo mc;
  recognition_history history;
  smoothing_checkpoints ckpt;
  fixed_lag_viterbi lag;
  product_lag_viterbi product_lag;
  fixed_lag_smoothing lag_smooth;

  // A located note of a contradiction (kept up to the capacity reserved in the constructor).
  void note_contradiction(std::int64_t at, int stream, bool malformed) {
    if (contradiction_log.size() < contradiction_log.capacity())
      contradiction_log.push_back({at, stream, malformed});
  }
};

const engine& engine_of(const filter& f);

// post.marg, post.run and post.end_now current (on first access after a step).
void compute_marginals(engine& e);

// The chains recognition, prediction and the composite Monte Carlo run on: the product chain in
// exact mode, else one chain per stream (built on first use).
std::vector<const product_chain*> chains_of(const engine& e);

}  // namespace maherp::runtime::filter_detail
