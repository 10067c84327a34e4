// Internals of the filter shared by its sources: per-stream chain data, the product chain of
// exact mode (a sparse, time-homogeneous transition matrix) and the filter's engine state.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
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

// Per-stream evidence factor over local states: exp(lambda(l) - shift) for label states and
// exp(0 - shift) for ended, shift chosen so the largest factor is 1 among states with mass.
struct engine {
  const tables* t = nullptr;
  filter_options o;
  filter_mode mode = filter_mode::exact;
  bool product = false;  // exact mode on the product chain (else per-stream forwards)
  std::vector<std::string> notes;
  std::int64_t seen = 0;
  std::vector<stream_model> streams;

  // Product mode.
  product_chain chain;
  std::vector<double> alpha, next, z, znext;        // over chain.states
  std::vector<std::vector<double>> local_evidence;  // per stream, over local states

  // Per-stream mode (single stream exact, or factorised): alpha over local states, normalised.
  std::vector<std::vector<double>> s_alpha, s_next, s_z, s_znext;
  // Same-stream factors: c_i = sum_n p(n|i) psi(i, n, meets) + p(end|i) (x cross factors).
  std::vector<std::vector<double>> s_g, s_q;  // single-stream kernel: (1 - h) / W, h / W
  std::vector<std::vector<double>> s_inv_c;   // per label 1 / c_i (0 where c_i = 0)
  std::vector<std::vector<double>> s_f;       // per label evidence factor of the current step
  std::vector<std::vector<double>> s_label_mass;  // per label mass of s_alpha
  std::vector<double> s_scale;                  // s_alpha[s] * s_scale[s] is the normalised belief
  std::vector<char> s_can_end;                  // the stream has a positive `end` transition
  std::vector<std::vector<double>> s_psi_next;  // per stream: labels × (labels+1): p(n|i) psi
  std::vector<std::vector<double>> s_cont, s_endw;  // per local state: cross factors (factorised)
  std::vector<std::vector<double>> s_newf;          // per label: cross factor on new segments
  std::vector<std::vector<double>> s_end_mass;      // per label: mass of ending segments
  // Per label: g = 1 at every run length below the longest (no hazard before it, as with a
  // fixed duration); the kernels then skip reading g, a x 1 being a.
  std::vector<std::vector<char>> s_unit_g;
  bool s_dead_ends = false;
  // Factorised cross terms: prefix sums over r of continuing / ending mass per label.
  std::vector<std::vector<double>> cross_c, cross_e;  // per stream: labels × (Dmax + 1)
  std::vector<std::vector<cross_pair>> cross_pairs;   // [s * S + u]: L_s × L_u

  // Beliefs after the last step (per stream, normalised).
  std::vector<std::vector<double>> marg;        // per stream over local states
  std::vector<std::vector<double>> label_post;  // per stream over labels
  std::vector<std::vector<double>> run_post;    // per stream over r - 1
  std::vector<double> end_now, ended;
  bool beliefs_dirty = true;  // label posteriors, P(ended), composites: on first access
  bool marg_dirty = true;     // marg, run_post, end_now: on first access after a step
  std::vector<std::vector<double>> comp_active, comp_error;  // per level over its labels
  std::vector<std::int64_t> comp_start;                      // per composite
  std::vector<int> comp_exact;                               // per composite: 1 exact
  // Projected belief of single-slot composites (see setup_composite_projection).
  struct projection {
    int stream = 0;
    std::vector<double> v, u;  // over the chain's states (per-stream mode: the stream's)
    std::vector<std::pair<std::size_t, std::size_t>> ranges;  // (offset, length) where v > 0
    bool dead_ends = false;                                    // u < 1 somewhere
    // v = 1 over every range: the dots skip reading it (a x 1 is a).
    bool unit_v = false;
  };
  std::vector<std::vector<projection>> comp_projection;  // per composite
  std::vector<std::vector<double>> comp_projected;       // per level over its labels
  // Standard error of comp_projected (0 where exact).
  std::vector<std::vector<double>> comp_projected_error;

  double log_evidence = 0;  // sum of log normalisers (joint with survival)
  double log_survival = 0;  // log Z_t
  double step_log_normaliser = 0;  // log p(X_t | X_0:t-1) of the last step
  // Factorised mode: the prior's survival by a mean-field recursion with zero evidence (beliefs
  // in s_z), where a dead end is possible; its cross factors in these buffers.
  bool f_survival = false;
  std::vector<std::vector<double>> z_marg, z_cont, z_endw, z_newf;
  std::vector<std::int64_t> contradictions;
  std::vector<contradiction> contradiction_log;  // where, per stream
  std::vector<double> history;  // recorded evidence, history_limit × label_count
  std::int64_t recorded = 0;
  std::vector<double> scratch;  // label_count
  std::vector<double> neutral;  // label_count zeros: the evidence of a malformed row
  // Per-stream chains for recognition and prediction outside product mode (built on first use).
  mutable std::vector<product_chain> stream_chains;

  // Smoothing checkpoints (one stream, filter_options::smoothing_checkpoints): the normalised
  // belief at samples 0, K, 2K, ... (K = ceil(sqrt(history))), row-major.
  std::int64_t ckpt_every = 0;  // K; 0 when off
  std::vector<double> ckpt;
  // Fixed-lag recognition, advanced with every step (see setup_fixed_lag).
  bool fl_on = false;
  std::size_t fl_ring = 1;
  std::vector<fixed_lag_state> fl;
  // Exact mode (lag > 0): the product chain's Viterbi advanced with every step, unshifted (the
  // same numbers as the off-line Viterbi over the record), the back-pointers of the last lag + 1
  // samples in a ring, and where the path restarted the best state before the cut.
  bool flp_on = false;
  chain_viterbi flp_viterbi;
  std::vector<std::uint32_t> flp_bp;        // (lag + 1) x states
  std::vector<std::uint32_t> flp_cut_pred;  // per slot: argmax delta at the sample before a cut
  // Fixed-lag smoothing (lag > 0), P(x_{t-lag} | X_0:t): per chain (the product chain, or each
  // stream's own) a ring of the last lag + 1 normalised filtered beliefs, the evidence rows
  // applied and where the forward restarted, and a backward pass over them on first access.
  bool fls_on = false, fls_dirty = true, fls_ready = false;
  std::vector<std::vector<double>> fls_alpha;  // per chain: (lag + 1) x states
  std::vector<double> fls_ev;                  // (lag + 1) x label_count
  std::vector<std::vector<char>> fls_cut;      // per chain, per slot: 0, 1 restarted, 2 ignored
  std::vector<char> step_cut;                  // per chain: what the last step did
  std::vector<std::vector<double>> fls_beta, fls_nb, fls_post;  // per chain over states
  std::vector<std::vector<double>> fls_lf;     // per stream over local states: evidence factor
  std::vector<std::vector<double>> fls_label;  // per stream: labels + ended

  // Composite beliefs by forward filtering, backward sampling over the last `mc_window` samples.
  bool mc_on = false;
  std::int64_t mc_window = 0;
  std::int64_t mc_future = 0;  // samples rolled forward for the projected beliefs
  std::int64_t last_cut = 0;  // the last contradiction: backward sampling stops there
  // Per chain: mc_window x states, slot t % window (single precision: sampling weights only).
  std::vector<std::vector<float>> mc_ring;
  std::vector<std::vector<std::uint64_t>> mc_pred_row;  // per chain: predecessors (transpose)
  std::vector<std::vector<std::uint32_t>> mc_pred_col;
  std::vector<std::vector<double>> mc_pred_prob;
  // Per-stream mode, per stream and label: S(d) = prod_{r<d} g(r) and the cumulative ending
  // mass C(d) = sum_{j<=d} S(j) q(j) c_l (index d = 0 .. max, C(0) = 0), so that the projection
  // draws a segment's final duration by one binary search instead of one draw per sample.
  std::vector<std::vector<std::vector<double>>> mc_survival, mc_cumulative_end;
};

const engine& engine_of(const filter& f);

// The chains recognition, prediction and the composite Monte Carlo run on: the product chain in
// exact mode, else one chain per stream (built on first use).
std::vector<const product_chain*> chains_of(const engine& e);
// Sets up the composite Monte Carlo (ring of forward beliefs, transposed chains) when some
// composite has no exact belief; a note when it would need too much memory.
void setup_composite_monte_carlo(engine& e);
// After a step: stores the current beliefs in the ring.
void record_composite_history(engine& e);
// Fills comp_active / comp_error / comp_start and comp_projected / comp_projected_error for the
// composites without an exact form: backward-sampled past, and for the projection forward
// rollouts of the chain, the instance search on each.
void composite_monte_carlo(engine& e);
// Fixed-lag recognition: the buffers (constructor), one step of the on-line Viterbi, and the
// label of stream s at sample target on the MAP path over the evidence up to t.
void setup_fixed_lag(engine& e);
void advance_fixed_lag(engine& e, std::int64_t t, std::span<const double> ll, bool restart);
int fixed_lag_label(const engine& e, std::size_t s, std::int64_t t, std::int64_t target);
// The same on the product chain (exact mode): the state at target on the MAP path over the
// evidence up to the last step.
void setup_product_viterbi(engine& e);
void advance_product_viterbi(engine& e, std::int64_t t, std::span<const double> ll);
std::size_t product_viterbi_state(const engine& e, std::int64_t target);
// Fixed-lag smoothing: the rings (constructor), the current belief into them (after a step),
// and P(label at t - lag | X_0:t) per stream into fls_label (on first access).
void setup_fixed_lag_smoothing(engine& e);
void record_fixed_lag_smoothing(engine& e, std::int64_t t, std::span<const double> ll);
void fixed_lag_smoothing(engine& e);
// The projected belief of single-slot composites: the functions v, u (once, after the chains
// are built), and comp_projected from the current belief.
void setup_composite_projection(engine& e);
void composite_projection(engine& e);

}  // namespace maherp::runtime::filter_detail
