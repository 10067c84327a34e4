// The recursive filter: the mode chosen once when it is built, the step that runs the mode's
// forward and then each feature's hook, and the beliefs it exposes (docs/filter.md). The modes
// live in filter_product.cpp and filter_stream.cpp, the features in filter_lag.cpp and
// filter_composites.cpp.
#include "maherp/runtime/filter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "filter_detail.hpp"

namespace maherp::runtime {

using filter_detail::engine;
using filter_detail::neg_inf;
using filter_detail::psi;
using filter_detail::stream_model;

std::string_view filter_mode_name(filter_mode m) {
  switch (m) {
    case filter_mode::automatic:
      return "automatic";
    case filter_mode::exact:
      return "exact";
    case filter_mode::factorised:
      return "factorised";
  }
  return "?";
}

namespace {

// Transitions in exact mode allowed before it is declared too large for memory (16 bytes each).
constexpr std::size_t max_chain_entries = std::size_t{1} << 26;

// The mode: exact on the product chain where it fits (one stream: its own forward is exact),
// else factorised, with a note saying why.
void choose_mode(engine& e, const tables& t, const filter_options& o) {
  std::vector<const stream_model*> all;
  for (const auto& m : e.streams) all.push_back(&m);
  const std::size_t size = filter_detail::product_size(all);
  const std::size_t S = e.streams.size();
  e.product = false;
  e.mode = filter_mode::exact;
  if (o.mode == filter_mode::factorised) {
    e.mode = filter_mode::factorised;
  } else if (S == 1 && o.mode == filter_mode::automatic) {
    // One stream: the per-stream forward is the exact forward, at O(L D + L^2) a step.
    e.mode = filter_mode::exact;
  } else if (o.mode == filter_mode::exact || size <= o.exact_state_limit) {
    // Forced exact runs whatever the state count, unless the chain would not fit in memory.
    e.product = size <= std::numeric_limits<std::uint32_t>::max() &&
                filter_detail::build_product_chain(t, all, max_chain_entries, e.exact.chain);
    if (!e.product) {
      e.mode = filter_mode::factorised;
      e.exact.chain = {};
      e.notes.push_back(fmt::format(
          "exact mode needs {} product states and too many transitions for memory: running "
          "factorised",
          size));
    }
  } else {
    e.mode = filter_mode::factorised;
    e.notes.push_back(
        fmt::format("exact mode would need {} product states (limit {}): running factorised", size,
                    o.exact_state_limit));
  }
  if (e.mode == filter_mode::factorised && S == 1)
    e.notes.push_back("one stream: factorised mode is exact");
  if (e.product)
    e.forward = &e.exact;
  else if (S <= 1)
    e.forward = &e.single;
  else
    e.forward = &e.factorised;
}

// Per stream: p(n | i) psi(i, n, meets), g, q, 1 / c_i, and the forward's buffers (the
// per-stream modes).
void setup_stream_kernels(engine& e, const tables& t) {
  const std::size_t S = e.streams.size();
  e.kernels.assign(S, {});
  e.per_stream.assign(S, {});
  for (std::size_t s = 0; s < S; ++s) {
    const stream_model& m = e.streams[s];
    const std::size_t L = m.label_count();
    filter_detail::stream_kernel& k = e.kernels[s];
    filter_detail::stream_forward& sf = e.per_stream[s];
    sf.alpha.assign(m.states, 0.0);
    sf.next.assign(m.states, 0.0);
    sf.end_mass.assign(L, 0.0);
    sf.f.assign(L, 0.0);
    sf.label_mass.assign(L, 0.0);
    k.psi_next.assign(L * (L + 1), 0.0);
    for (std::size_t i = 0; i < L; ++i)
      for (std::size_t n = 0; n <= L; ++n) {
        const double p = m.transition[i * (L + 1) + n];
        k.psi_next[i * (L + 1) + n] =
            n == L ? p : p * psi(t, m.labels[i], m.labels[n], allen::basic::meets);
      }
    k.g.assign(m.states, 0.0);
    k.q.assign(m.states, 0.0);
    k.inv_c.assign(L, 0.0);
    k.unit_g.assign(L, 0);
    for (std::size_t i = 0; i < L; ++i) {
      double c = 0;
      for (std::size_t n = 0; n <= L; ++n) c += k.psi_next[i * (L + 1) + n];
      if (!(c > 0)) k.dead_end = true;
      if (c > 0) k.inv_c[i] = 1 / c;
      if (k.psi_next[i * (L + 1) + L] > 0) k.can_end = true;
      for (int r = 1; r <= m.max_run[i]; ++r) {
        const std::size_t j = m.offset[i] + static_cast<std::size_t>(r - 1);
        const double h = m.hazard[j], W = (1 - h) + h * c;
        if (W > 0) {
          k.g[j] = (1 - h) / W;
          k.q[j] = h / W;
        }
      }
      const double* gi = k.g.data() + m.offset[i];
      k.unit_g[i] =
          std::all_of(gi, gi + (m.max_run[i] - 1), [](double g) { return g == 1.0; }) ? 1 : 0;
    }
  }
}

void init_engine(engine& e, const tables& t, const filter_options& o) {
  e.t = &t;
  e.o = o;
  e.streams.clear();
  for (std::size_t s = 0; s < t.streams.size(); ++s)
    e.streams.push_back(filter_detail::make_stream_model(t, static_cast<int>(s)));
  choose_mode(e, t, o);
  if (e.product) {
    e.exact.setup(e);
  } else {
    setup_stream_kernels(e, t);
    if (e.forward == &e.factorised) {
      e.factorised.setup(e);
    } else if (e.streams.size() == 1 && e.kernels[0].dead_end) {
      // The survival Z_t of one stream's prior, where a dead end is possible.
      e.single.dead_ends = true;
      e.per_stream[0].z.assign(e.streams[0].states, 0.0);
      e.per_stream[0].znext.assign(e.streams[0].states, 0.0);
    }
  }
  e.post.setup(t, e.streams);
  e.comp.setup(t);
  e.history.values.assign(
      static_cast<std::size_t>(std::max<std::int64_t>(o.history, 0)) * t.label_count(), 0.0);
  e.scratch.assign(t.label_count(), 0.0);
  e.neutral.assign(t.label_count(), 0.0);
  e.mc.setup(e);
  e.comp.setup_projection(e);
  e.lag.setup(e);
  e.lag_smooth.setup(e);
  e.product_lag.setup(e);
  e.ckpt.setup(e);
  e.contradictions.reserve(4096);  // recorded without allocating; later ones are counted only
  e.contradiction_log.reserve(4096);
}

void reset_engine(engine& e) {
  e.seen = 0;
  e.log_evidence = 0;
  e.log_survival = 0;
  e.step_log_normaliser = 0;
  e.history.recorded = 0;
  e.mc.last_cut = 0;
  e.lag_smooth.dirty = true;
  std::fill(e.lag_smooth.step_cut.begin(), e.lag_smooth.step_cut.end(), 0);
  e.contradictions.clear();
  e.contradiction_log.clear();
}

// One step: the mode's forward, then each feature's hook, in this order.
bool engine_step_inner(engine& e, std::span<const double> ll) {
  const std::int64_t t = e.seen;
  bool consistent = true;
  // NaN or +inf is no likelihood: the sample counts as a contradiction and its evidence is
  // replaced by "no information" (0 for every label).
  for (double v : ll)
    if (std::isnan(v) || v == std::numeric_limits<double>::infinity()) {
      consistent = false;
      e.note_contradiction(t, -1, true);
      ll = e.neutral;
      break;
    }
  if (!e.forward->step(e, t, ll)) consistent = false;
  e.lag.advance(e, t, ll, !consistent && t > 0);
  e.product_lag.advance(e, t, ll);
  e.lag_smooth.record(e, t, ll);
  e.ckpt.record(e, t);
  if (!consistent && e.contradictions.size() < e.contradictions.capacity())
    e.contradictions.push_back(t);
  e.history.record(t, ll);
  e.seen = t + 1;
  if (!consistent) e.mc.last_cut = t;
  e.mc.record(e);
  e.post.beliefs_dirty = true;
  e.post.marg_dirty = true;
  return consistent;
}

bool engine_step(engine& e, std::span<const double> ll) {
  const double log_p_before = e.log_evidence - e.log_survival;
  const bool consistent = engine_step_inner(e, ll);
  e.step_log_normaliser = (e.log_evidence - e.log_survival) - log_p_before;
  return consistent;
}

// Label posteriors, P(ended) and composite beliefs: computed on first access after a step. In
// per-stream mode the label masses come from the step itself (one stream) or one pass over
// each stream's belief, without the marginals over run lengths.
void compute_beliefs(engine& e) {
  if (!e.post.beliefs_dirty) return;
  e.post.beliefs_dirty = false;
  e.forward->label_posteriors(e);
  e.comp.exact_active(e);
  // The exact projections first (NaN for the others), then the Monte Carlo fills the others.
  e.comp.project(e);
  e.mc.estimate(e);
}

}  // namespace

namespace filter_detail {

void posteriors::setup(const tables&, const std::vector<stream_model>& streams) {
  const std::size_t S = streams.size();
  marg.resize(S);
  label.resize(S);
  run.resize(S);
  for (std::size_t s = 0; s < S; ++s) {
    marg[s].assign(streams[s].states, 0.0);
    label[s].assign(streams[s].label_count(), 0.0);
    run[s].assign(static_cast<std::size_t>(streams[s].max_duration), 0.0);
  }
  end_now.assign(S, 0.0);
  ended.assign(S, 0.0);
}

// Marginals per stream over local states, run-length posteriors and P(end now): computed on
// first access after a step (they cost a pass over every state; the label posteriors, P(ended)
// and the composite beliefs do not need them in per-stream mode).
void compute_marginals(engine& e) {
  if (!e.post.marg_dirty) return;
  e.post.marg_dirty = false;
  e.forward->marginals(e);
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    std::fill(e.post.run[s].begin(), e.post.run[s].end(), 0.0);
    for (std::size_t i = 0; i < m.label_count(); ++i) {
      const double* a = e.post.marg[s].data() + m.offset[i];
      double* rp = e.post.run[s].data();
      for (int r = 0; r < m.max_run[i]; ++r) rp[r] += a[r];
    }
  }
}

void recognition_history::record(std::int64_t t, std::span<const double> ll) {
  if (t < static_cast<std::int64_t>(values.size() / std::max<std::size_t>(ll.size(), 1)) &&
      !ll.empty()) {
    std::copy(
        ll.begin(), ll.end(),
        values.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(t) * ll.size()));
    recorded = t + 1;
  }
}

void smoothing_checkpoints::setup(engine& e) {
  every = 0;
  values.clear();
  const filter_options& o = e.o;
  if (o.smoothing_checkpoints && !e.product && e.streams.size() == 1 && o.history > 0) {
    every = static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(o.history))));
    const auto blocks = static_cast<std::size_t>((o.history + every - 1) / every);
    values.assign(blocks * e.streams[0].states, 0.0);
  }
}

void smoothing_checkpoints::record(engine& e, std::int64_t t) {
  if (every > 0 && t % every == 0) {
    const std::size_t N = e.streams[0].states, k = static_cast<std::size_t>(t / every);
    if ((k + 1) * N <= values.size()) {
      const double sc = e.per_stream[0].scale;
      const double* a = e.per_stream[0].alpha.data();
      double* out = values.data() + k * N;
      for (std::size_t j = 0; j < N; ++j) out[j] = a[j] * sc;
    }
  }
}

}  // namespace filter_detail

filter::filter(const tables& t, const filter_options& o)
    : engine_(std::make_unique<filter_detail::engine>()) {
  init_engine(*engine_, t, o);
  reset_engine(*engine_);
}
filter::~filter() = default;
filter::filter(filter&&) noexcept = default;
filter& filter::operator=(filter&&) noexcept = default;

filter_mode filter::mode() const {
  return engine_->mode;
}
std::vector<std::string> filter::notes() const {
  auto n = engine_->notes;
  if (engine_->seen > static_cast<std::int64_t>(engine_->history.recorded) &&
      engine_->history.recorded >= 0 && engine_->seen > 0)
    n.push_back(fmt::format("only the first {} samples are kept for recognition and smoothing",
                            engine_->history.recorded));
  if (engine_->mode == filter_mode::factorised && engine_->streams.size() > 1)
    n.push_back(engine_->factorised.survival.on
                    ? "factorised mode: log p(X_1:t) is approximate (mean field), its survival "
                      "Z_t too"
                    : "factorised mode: log p(X_1:t) is approximate (mean field)");
  return n;
}
const tables& filter::model() const {
  return *engine_->t;
}
const filter_options& filter::options() const {
  return engine_->o;
}
void filter::reset() {
  reset_engine(*engine_);
}
bool filter::step(std::span<const double> log_likelihoods) {
  if (log_likelihoods.size() != engine_->t->label_count())
    throw std::invalid_argument(
        fmt::format("filter::step: {} log-likelihoods given, the tables have {} labels",
                    log_likelihoods.size(), engine_->t->label_count()));
  return engine_step(*engine_, log_likelihoods);
}
bool filter::step(evidence_source& source) {
  auto& sc = engine_->scratch;
  if (!source.evidence_at(engine_->seen, sc)) return false;
  engine_step(*engine_, sc);
  return true;
}
std::int64_t filter::samples_seen() const {
  return engine_->seen;
}
std::span<const double> filter::label_posterior(int stream) const {
  compute_beliefs(*engine_);
  return engine_->post.label.at(static_cast<std::size_t>(stream));
}
std::span<const double> filter::run_length_posterior(int stream) const {
  compute_marginals(*engine_);
  return engine_->post.run.at(static_cast<std::size_t>(stream));
}
double filter::end_now_probability(int stream) const {
  compute_marginals(*engine_);
  return engine_->post.end_now.at(static_cast<std::size_t>(stream));
}
double filter::stream_ended_probability(int stream) const {
  compute_beliefs(*engine_);
  return engine_->post.ended.at(static_cast<std::size_t>(stream));
}
std::span<const double> filter::composite_active(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp.active.at(static_cast<std::size_t>(level));
}
std::span<const double> filter::composite_projected(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp.projected.at(static_cast<std::size_t>(level));
}
std::span<const double> filter::composite_projected_error(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp.projected_error.at(static_cast<std::size_t>(level));
}
std::span<const double> filter::composite_active_error(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp.error.at(static_cast<std::size_t>(level));
}
bool filter::fixed_lag_online() const {
  return (engine_->lag.on || engine_->product_lag.on) && engine_->history.recorded == engine_->seen;
}
std::span<const double> filter::fixed_lag_posterior(int stream) const {
  engine_->lag_smooth.compute(*engine_);
  const auto& v = engine_->lag_smooth.label;
  if (!engine_->lag_smooth.ready || stream < 0 || static_cast<std::size_t>(stream) >= v.size())
    return {};
  return v[static_cast<std::size_t>(stream)];
}
std::int64_t filter::composite_start(int composite) const {
  compute_beliefs(*engine_);
  return engine_->comp.start.at(static_cast<std::size_t>(composite));
}
double filter::log_evidence() const {
  return engine_->log_evidence - engine_->log_survival;
}
double filter::last_log_normaliser() const {
  return engine_->step_log_normaliser;
}
double filter::log_survival() const {
  return engine_->log_survival;
}
std::span<const std::int64_t> filter::contradictions() const {
  return engine_->contradictions;
}
std::span<const contradiction> filter::contradiction_notes() const {
  return engine_->contradiction_log;
}
std::size_t filter::product_state_count() const {
  std::vector<const stream_model*> all;
  for (const auto& m : engine_->streams) all.push_back(&m);
  return filter_detail::product_size(all);
}
std::int64_t filter::recorded() const {
  return engine_->history.recorded;
}
std::span<const double> filter::recorded_evidence(std::int64_t t) const {
  const std::size_t L = engine_->t->label_count();
  return std::span<const double>(engine_->history.values)
      .subspan(static_cast<std::size_t>(t) * L, L);
}

namespace filter_detail {
const engine& engine_of(const filter& f) {
  return f.detail();
}
}  // namespace filter_detail

}  // namespace maherp::runtime
