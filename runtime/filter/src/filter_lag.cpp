// On-line fixed-lag recognition: the Viterbi recursion over each stream's (label, run length)
// chain advanced with every step, and a traceback of at most `lag` samples through a ring of the
// last lag + 1 samples' back-pointers, and the fixed-lag smoothing behind their confidences
// (docs/filter.md, "Recognition").
#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "filter_detail.hpp"
#include "kernels.hpp"

namespace maherp::runtime::filter_detail {

namespace {
double safe_log(double p) { return p > 0 ? std::log(p) : neg_inf; }
}  // namespace

void fixed_lag_viterbi::setup(engine& e) {
  e.lag.on = !e.product && e.o.lag > 0 && !e.streams.empty();
  if (!e.lag.on) return;
  e.lag.ring = static_cast<std::size_t>(e.o.lag) + 1;
  e.lag.streams.assign(e.streams.size(), {});
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    const std::size_t L = m.label_count();
    auto& v = e.lag.streams[s];
    v.log_g.resize(m.states);
    v.log_q.resize(m.states);
    for (std::size_t j = 0; j < m.states; ++j) {
      v.log_g[j] = safe_log(e.kernels[s].g[j]);
      v.log_q[j] = safe_log(e.kernels[s].q[j]);
    }
    v.log_psi.resize(L * (L + 1));
    for (std::size_t k = 0; k < L * (L + 1); ++k) v.log_psi[k] = safe_log(e.kernels[s].psi_next[k]);
    v.log_initial.resize(L);
    for (std::size_t i = 0; i < L; ++i) v.log_initial[i] = safe_log(m.initial[i]);
    v.first_end.resize(L);
    for (std::size_t i = 0; i < L; ++i) {
      std::size_t r = 0;
      const std::size_t M = static_cast<std::size_t>(m.max_run[i]);
      while (r + 1 < M && v.log_q[m.offset[i] + r] == neg_inf) ++r;
      v.first_end[i] = r;
    }
    v.delta.assign(m.states, neg_inf);
    v.next.assign(m.states, neg_inf);
    v.best_end.assign(L, neg_inf);
    v.best_end_run.assign(L, 0);
    v.bp.assign(e.lag.ring * L, {-1, 0, -1});
    v.ended_since.assign(e.lag.ring, -1);
    v.ended_pred.assign(e.lag.ring, {-1, 0, -1});
  }
}

// delta_t from delta_{t-1} and the evidence at t (`restart`: the record is cut at t, as the
// off-line Viterbi cuts it at a contradiction: every stream starts afresh from `initial`, its
// predecessor the best state at t - 1).
void fixed_lag_viterbi::advance(engine& e, std::int64_t t, std::span<const double> ll,
                                bool restart) {
  if (!e.lag.on) return;
  const std::size_t R = e.lag.ring;
  const std::size_t slot = static_cast<std::size_t>(t) % R;
  const std::size_t prev_slot = static_cast<std::size_t>(t + static_cast<std::int64_t>(R) - 1) % R;
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    const std::size_t L = m.label_count();
    auto& v = e.lag.streams[s];
    // Values are kept relative to the previous step's best (shift), so they stay small.
    const double shift = t == 0 ? 0.0 : v.best;
    std::fill(v.next.begin(), v.next.end(), neg_inf);
    fixed_lag_state::pointer* bp = v.bp.data() + slot * L;
    if (t == 0 || restart) {
      // The best path before the cut (or, after a piece without any path, the one before it).
      if (t == 0)
        v.piece_pred = {-1, 0, -1};
      else if (v.best_state.label != -1)
        v.piece_pred = v.best_state;
      v.piece_start = t;
      const fixed_lag_state::pointer pred = v.piece_pred;
      for (std::size_t n = 0; n < L; ++n) {
        v.next[m.offset[n]] = v.log_initial[n] +
                              ll[static_cast<std::size_t>(m.labels[n])] - shift;
        bp[n] = pred;
      }
      if (L == 0) v.next[m.ended()] = 0;
      v.ended_since[slot] = L == 0 ? 0 : -1;
      v.ended_pred[slot] = {-1, 0, -1};
    } else {
      for (std::size_t i = 0; i < L; ++i) {
        const std::size_t off = m.offset[i], M = static_cast<std::size_t>(m.max_run[i]);
        const double* d = v.delta.data() + off;
        double best = neg_inf;
        int best_r = 0;
        for (std::size_t k = v.first_end[i]; k < M; ++k) {
          const double x = d[k] + v.log_q[off + k];
          if (x > best) {
            best = x;
            best_r = static_cast<int>(k) + 1;
          }
        }
        v.best_end[i] = best;
        v.best_end_run[i] = best_r;
        const double c = ll[static_cast<std::size_t>(m.labels[i])] - shift;
        const double* lg = v.log_g.data() + off;
        double* o = v.next.data() + off + 1;
        for (std::size_t k = 0; k + 1 < M; ++k) o[k] = d[k] + lg[k] + c;
      }
      for (std::size_t n = 0; n <= L; ++n) {
        double best = neg_inf;
        int bl = -1;
        for (std::size_t i = 0; i < L; ++i) {
          const double x = v.best_end[i] + v.log_psi[i * (L + 1) + n];
          if (x > best) {
            best = x;
            bl = static_cast<int>(i);
          }
        }
        const fixed_lag_state::pointer pred{
            bl, bl < 0 ? 0 : v.best_end_run[static_cast<std::size_t>(bl)], t - 1};
        if (n < L) {
          v.next[m.offset[n]] = best + ll[static_cast<std::size_t>(m.labels[n])] - shift;
          bp[n] = bl < 0 ? fixed_lag_state::pointer{-1, 0, -1} : pred;
        } else {
          // `ended`: stay ended (evidence 0) or end the stream now.
          const double stay = v.delta[m.ended()] - shift;
          const double now = best - shift;
          if (now > stay) {
            v.next[m.ended()] = now;
            v.ended_since[slot] = t;
            v.ended_pred[slot] = pred;
          } else {
            v.next[m.ended()] = stay;
            v.ended_since[slot] = v.ended_since[prev_slot];
            v.ended_pred[slot] = v.ended_pred[prev_slot];
          }
        }
      }
    }
    // The best state at t (the end of the MAP path over the evidence so far).
    double best = neg_inf;
    std::size_t at = m.ended();
    for (std::size_t j = 0; j < m.states; ++j)
      if (v.next[j] > best) {
        best = v.next[j];
        at = j;
      }
    std::swap(v.delta, v.next);
    v.best = best == neg_inf ? 0.0 : best;
    v.best_state = best == neg_inf ? fixed_lag_state::pointer{-1, 0, -1}
                   : at == m.ended()
                       ? fixed_lag_state::pointer{-2, 0, t}
                       : fixed_lag_state::pointer{m.state_label[at], m.state_run[at], t};
  }
}

// The label of stream s at sample `target` on the MAP path ending at the best state at t:
// back through the segments that started after target (at most lag samples).
int fixed_lag_viterbi::label(const engine& e, std::size_t s, std::int64_t target) const {
  const stream_model& m = e.streams[s];
  const auto& v = e.lag.streams[s];
  const std::size_t R = e.lag.ring, L = m.label_count();
  fixed_lag_state::pointer x = v.best_state;
  if (x.label == -1) {
    // The current piece has no path: no segments in it; before it, the path that led to the cut.
    if (target >= v.piece_start) return -1;
    x = v.piece_pred;
  }
  while (x.label != -1 && x.time >= target) {
    if (x.label == -2) {
      const std::int64_t since = v.ended_since[static_cast<std::size_t>(x.time) % R];
      if (since < 0 || since <= target) return -1;
      x = v.ended_pred[static_cast<std::size_t>(x.time) % R];
      continue;
    }
    const std::int64_t start = x.time - x.run + 1;
    if (start <= target) return m.labels[static_cast<std::size_t>(x.label)];
    x = v.bp[(static_cast<std::size_t>(start) % R) * L + static_cast<std::size_t>(x.label)];
  }
  return -1;
}

}  // namespace maherp::runtime::filter_detail

namespace maherp::runtime::filter_detail {

// Fixed-lag smoothing (docs/filter.md, "Recognition"): P(x_{t-k} | X_0:t) = alpha_{t-k}(x)
// beta_{t-k}(x) / sum, beta_t = 1 and beta_{v-1}(x) = sum_y P(x -> y) f_v(y) beta_v(y), on the
// chain the forward ran on (the product chain in exact mode over several streams, else each
// stream's own (label, run length) chain), cut where the forward restarted (beta_{v-1} = 1).

namespace {
// Floats of kept beliefs the smoothing may hold (256 MiB of doubles).
constexpr double max_smoothing_entries = 32.0 * 1024 * 1024;

std::size_t chain_count(const engine& e) {
  return e.product ? 1 : e.streams.size();
}
std::size_t chain_states(const engine& e, std::size_t k) {
  return e.product ? e.exact.chain.states : e.streams[k].states;
}

// Evidence factor of stream m over its local states at a sample: exp(lambda(l) - shift) for
// label states, exp(-shift) for `ended` (capped against overflow), shift the largest label score.
void local_factors(const stream_model& m, const double* ll, double* f) {
  const double shift = kernels::record_shift(m.labels, ll);
  for (std::size_t i = 0; i < m.label_count(); ++i) {
    const double v = std::exp(ll[static_cast<std::size_t>(m.labels[i])] - shift);
    std::fill(f + m.offset[i], f + m.offset[i] + static_cast<std::size_t>(m.max_run[i]), v);
  }
  f[m.ended()] = kernels::ended_factor(shift);
}

void normalise_by_max(std::vector<double>& v) {
  double mx = 0;
  for (double x : v) mx = std::max(mx, x);
  if (mx > 0) {
    const double inv = 1 / mx;
    for (double& x : v) x *= inv;
  }
}
}  // namespace

void fixed_lag_smoothing::setup(engine& e) {
  e.lag_smooth.on = false;
  e.lag_smooth.dirty = true;
  e.lag_smooth.ready = false;
  if (e.o.lag <= 0 || e.streams.empty()) return;
  const std::size_t R = static_cast<std::size_t>(e.o.lag) + 1, K = chain_count(e);
  double entries = 0;
  for (std::size_t k = 0; k < K; ++k)
    entries += static_cast<double>(R + 3) * static_cast<double>(chain_states(e, k));
  if (entries > max_smoothing_entries) {
    e.notes.push_back(
        fmt::format("fixed-lag confidences would keep {:.0f} MiB of filtered beliefs: not computed",
                    entries * 8 / 1048576));
    return;
  }
  e.lag_smooth.on = true;
  e.lag_smooth.alpha.assign(K, {});
  e.lag_smooth.cut.assign(K, std::vector<char>(R, 0));
  e.lag_smooth.step_cut.assign(K, 0);
  e.lag_smooth.beta.assign(K, {});
  e.lag_smooth.nb.assign(K, {});
  e.lag_smooth.post.assign(K, {});
  for (std::size_t k = 0; k < K; ++k) {
    const std::size_t N = chain_states(e, k);
    e.lag_smooth.alpha[k].assign(R * N, 0.0);
    e.lag_smooth.beta[k].assign(N, 1.0);
    e.lag_smooth.nb[k].assign(N, 0.0);
    e.lag_smooth.post[k].assign(N, 0.0);
  }
  e.lag_smooth.evidence.assign(R * e.t->label_count(), 0.0);
  e.lag_smooth.lf.assign(e.streams.size(), {});
  e.lag_smooth.label.assign(e.streams.size(), {});
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    e.lag_smooth.lf[s].assign(e.streams[s].states, 0.0);
    e.lag_smooth.label[s].assign(e.streams[s].label_count() + 1, 0.0);
  }
}

void fixed_lag_smoothing::record(engine& e, std::int64_t t, std::span<const double> ll) {
  if (!e.lag_smooth.on) return;
  const std::size_t R = static_cast<std::size_t>(e.o.lag) + 1;
  const std::size_t slot = static_cast<std::size_t>(t) % R;
  std::copy(ll.begin(), ll.end(),
            e.lag_smooth.evidence.begin() + static_cast<std::ptrdiff_t>(slot * ll.size()));
  for (std::size_t k = 0; k < e.lag_smooth.alpha.size(); ++k) {
    const std::size_t N = chain_states(e, k);
    double* dst = e.lag_smooth.alpha[k].data() + slot * N;
    const belief_view b = e.forward->belief(e, k);
    for (std::size_t j = 0; j < N; ++j) dst[j] = b.values[j] * b.scale;
    e.lag_smooth.cut[k][slot] = e.lag_smooth.step_cut[k];
    e.lag_smooth.step_cut[k] = 0;
  }
  e.lag_smooth.dirty = true;
}

namespace {

// One step of the backward on the product chain: beta_{v-1} from beta_v and the evidence at v,
// normalised by its largest entry.
void product_backward(engine& e, const double* ll, const std::vector<double>& bk,
                      std::vector<double>& nbk) {
  const product_chain& c = e.exact.chain;
  const std::size_t N = c.states;
  for (std::size_t s = 0; s < c.streams.size(); ++s)
    local_factors(*c.streams[s], ll, e.lag_smooth.lf[s].data());
  // fy(y) = f_v(y) beta_v(y), then beta_{v-1}(x) = sum_y P(x -> y) fy(y).
  auto& fy = e.lag_smooth.post[0];
  for (std::size_t y = 0; y < N; ++y) {
    double f = bk[y];
    std::size_t rest = y;
    for (std::size_t s = 0; s < c.streams.size() && f != 0; ++s) {
      const std::size_t n = c.streams[s]->states;
      f *= e.lag_smooth.lf[s][rest % n];
      rest /= n;
    }
    fy[y] = f;
  }
  for (std::size_t x = 0; x < N; ++x) {
    double b = 0;
    for (std::uint64_t q = c.row[x]; q < c.row[x + 1]; ++q) b += c.prob[q] * fy[c.col[q]];
    nbk[x] = b;
  }
  normalise_by_max(nbk);
}

// One step of the backward on stream k's own chain: beta_{v-1} from beta_v (times inv) and the
// evidence at v, unnormalised; returns 1 / its largest entry, folded into the next step.
double stream_backward(engine& e, std::size_t k, const double* ll, double inv,
                       const std::vector<double>& bk, std::vector<double>& nbk) {
  // The transpose of the stream's own step: continue with g, end with q into
  // sum_n p(n | l) psi(l, n, meets) f_n beta(n, 1) + p(end | l) f_end beta(ended); the
  // label's evidence factors (times the last scale) in the first L + 1 entries of lf.
  const stream_model& m = e.streams[k];
  const std::size_t L = m.label_count();
  double* f = e.lag_smooth.lf[k].data();
  const double shift = kernels::record_shift(m.labels, ll);
  for (std::size_t i = 0; i < L; ++i)
    f[i] = std::exp(ll[static_cast<std::size_t>(m.labels[i])] - shift) * inv;
  f[L] = kernels::ended_factor(shift) * inv;
  const double* g = e.kernels[k].g.data();
  const double* q = e.kernels[k].q.data();
  const double* psi = e.kernels[k].psi_next.data();
  const double be = f[L] * bk[m.ended()];
  nbk[m.ended()] = be;
  double mx = be;
  for (std::size_t i = 0; i < L; ++i) {
    double B = psi[i * (L + 1) + L] * be;
    for (std::size_t n = 0; n < L; ++n) B += psi[i * (L + 1) + n] * f[n] * bk[m.offset[n]];
    const std::size_t off = m.offset[i], M = static_cast<std::size_t>(m.max_run[i]);
    const double fi = f[i];
    const double* __restrict gi = g + off;
    const double* __restrict qi = q + off;
    const double* __restrict bi = bk.data() + off + 1;
    double* __restrict o = nbk.data() + off;
    double m0 = 0, m1 = 0;
    std::size_t r = 0;
    for (; r + 2 < M; r += 2) {
      o[r] = gi[r] * fi * bi[r] + qi[r] * B;
      o[r + 1] = gi[r + 1] * fi * bi[r + 1] + qi[r + 1] * B;
      m0 = std::max(m0, o[r]);
      m1 = std::max(m1, o[r + 1]);
    }
    for (; r + 1 < M; ++r) {
      o[r] = gi[r] * fi * bi[r] + qi[r] * B;
      m0 = std::max(m0, o[r]);
    }
    o[M - 1] = qi[M - 1] * B;
    mx = std::max({mx, m0, m1, o[M - 1]});
  }
  return mx > 0 ? 1 / mx : 1.0;
}

}  // namespace

void fixed_lag_smoothing::compute(engine& e) {
  if (!e.lag_smooth.dirty) return;
  e.lag_smooth.dirty = false;
  e.lag_smooth.ready = false;
  if (!e.lag_smooth.on) return;
  const std::int64_t t = e.seen - 1, target = t - e.o.lag;
  if (target < 0) return;
  const std::size_t R = static_cast<std::size_t>(e.o.lag) + 1, LC = e.t->label_count();
  for (auto& v : e.lag_smooth.label) std::fill(v.begin(), v.end(), 0.0);
  for (std::size_t k = 0; k < chain_count(e); ++k) {
    const std::size_t N = chain_states(e, k);
    auto& bk = e.lag_smooth.beta[k];
    auto& nbk = e.lag_smooth.nb[k];
    std::fill(bk.begin(), bk.end(), 1.0);
    double inv = 1;  // per-stream chain: 1 / max of the last beta, folded into the next factors
    for (std::int64_t v = t; v > target; --v) {
      const std::size_t slot = static_cast<std::size_t>(v) % R;
      if (e.lag_smooth.cut[k][slot] != 0) {
        // The forward restarted at v: the evidence from v on says nothing about v - 1.
        std::fill(bk.begin(), bk.end(), 1.0);
        inv = 1;
        continue;
      }
      const double* ll = e.lag_smooth.evidence.data() + slot * LC;
      if (e.product)
        product_backward(e, ll, bk, nbk);
      else
        inv = stream_backward(e, k, ll, inv, bk, nbk);
      std::swap(bk, nbk);
    }
    // The posterior at the target: alpha_target beta_target, normalised, summed per stream.
    const double* a = e.lag_smooth.alpha[k].data() + (static_cast<std::size_t>(target) % R) * N;
    auto& pk = e.lag_smooth.post[k];
    double z = 0;
    for (std::size_t x = 0; x < N; ++x) z += (pk[x] = a[x] * bk[x]);
    if (!(z > 0)) {
      // Every product underflowed: the filtered belief alone.
      z = 0;
      for (std::size_t x = 0; x < N; ++x) z += (pk[x] = a[x]);
    }
    const double zinv = z > 0 ? 1 / z : 0.0;
    if (e.product) {
      const product_chain& c = e.exact.chain;
      for (std::size_t x = 0; x < N; ++x) {
        if (pk[x] == 0) continue;
        std::size_t rest = x;
        for (std::size_t s = 0; s < c.streams.size(); ++s) {
          const stream_model& m = *c.streams[s];
          const std::size_t j = rest % m.states;
          rest /= m.states;
          const int i = m.state_label[j];
          e.lag_smooth.label[s][i < 0 ? m.label_count() : static_cast<std::size_t>(i)] +=
              pk[x] * zinv;
        }
      }
    } else {
      const stream_model& m = e.streams[k];
      for (std::size_t j = 0; j < N; ++j) {
        const int i = m.state_label[j];
        e.lag_smooth.label[k][i < 0 ? m.label_count() : static_cast<std::size_t>(i)] +=
            pk[j] * zinv;
      }
    }
  }
  e.lag_smooth.ready = true;
}

}  // namespace maherp::runtime::filter_detail

namespace maherp::runtime::filter_detail {

// The Viterbi over a chain's states, and its on-line use over the product chain (exact mode,
// lag > 0): advanced with every step, only the last lag + 1 samples' back-pointers kept.
namespace {
// Back-pointers the on-line product Viterbi may keep (1 GiB of 32-bit entries).
constexpr double max_product_pointers = 256.0 * 1024 * 1024;
}  // namespace

void chain_viterbi::setup(const product_chain& c) {
  chain = &c;
  delta.assign(c.states, neg_inf);
  next.assign(c.states, neg_inf);
  ll.assign(c.states, 0.0);
  logp.resize(c.prob.size());
  for (std::size_t k = 0; k < c.prob.size(); ++k) logp[k] = std::log(c.prob[k]);
  restart_log(c, restart);
}

bool chain_viterbi::step(std::int64_t t, const double* row, std::uint32_t* bp,
                         std::uint32_t& cut_pred) {
  const product_chain& c = *chain;
  const std::size_t N = c.states;
  // Each state's log-likelihood: the sum over streams of the active label's score.
  for (std::size_t x = 0; x < N; ++x) {
    double v = 0;
    for (std::size_t s = 0; s < c.streams.size(); ++s) {
      const stream_model& m = *c.streams[s];
      const int i = m.state_label[c.local(x, s)];
      if (i >= 0) v += row[static_cast<std::size_t>(m.labels[static_cast<std::size_t>(i)])];
    }
    ll[x] = v;
  }
  std::fill(bp, bp + N, no_pointer);
  if (t == 0) {
    for (std::size_t x = 0; x < N; ++x)
      next[x] = c.initial[x] > 0 ? std::log(c.initial[x]) : neg_inf;
  } else {
    std::fill(next.begin(), next.end(), neg_inf);
    for (std::size_t x = 0; x < N; ++x) {
      const double d = delta[x];
      if (d == neg_inf) continue;
      for (std::uint64_t k = c.row[x]; k < c.row[x + 1]; ++k) {
        const double v = d + logp[k];
        if (v > next[c.col[k]]) {
          next[c.col[k]] = v;
          bp[c.col[k]] = static_cast<std::uint32_t>(x);
        }
      }
    }
  }
  double best = neg_inf;
  for (std::size_t x = 0; x < N; ++x) {
    next[x] += ll[x];
    if (std::isnan(next[x])) next[x] = neg_inf;
    best = std::max(best, next[x]);
  }
  bool restarted = false;
  if (best == neg_inf && t > 0) {
    // A contradiction: the path restarts (as the filter does); before the cut it is the best
    // path ending at t - 1.
    restarted = true;
    cut_pred = static_cast<std::uint32_t>(best_state());
    std::fill(bp, bp + N, no_pointer);
    for (std::size_t x = 0; x < N; ++x) {
      next[x] = restart[x] + ll[x];
      if (std::isnan(next[x])) next[x] = neg_inf;
      best = std::max(best, next[x]);
    }
    // Even the restart gives the evidence no mass: it is ignored, as in the filter.
    if (best == neg_inf) std::copy(restart.begin(), restart.end(), next.begin());
  } else if (best == neg_inf) {
    for (std::size_t x = 0; x < N; ++x)
      next[x] = c.initial[x] > 0 ? std::log(c.initial[x]) : neg_inf;
  }
  std::swap(delta, next);
  return restarted;
}

std::size_t chain_viterbi::best_state() const {
  return static_cast<std::size_t>(std::max_element(delta.begin(), delta.end()) - delta.begin());
}

void product_lag_viterbi::setup(engine& e) {
  e.product_lag.on = false;
  if (!e.product || e.o.lag <= 0 || e.streams.empty()) return;
  const std::size_t R = static_cast<std::size_t>(e.o.lag) + 1, N = e.exact.chain.states;
  if (static_cast<double>(R) * static_cast<double>(N) > max_product_pointers) {
    e.notes.push_back(
        "the on-line fixed-lag Viterbi over the product chain would keep too many back-pointers: "
        "each fixed-lag call reruns the Viterbi");
    return;
  }
  e.product_lag.on = true;
  e.product_lag.viterbi.setup(e.exact.chain);
  e.product_lag.bp.assign(R * N, chain_viterbi::no_pointer);
  e.product_lag.cut_pred.assign(R, 0);
}

void product_lag_viterbi::advance(engine& e, std::int64_t t, std::span<const double> ll) {
  if (!e.product_lag.on) return;
  const std::size_t N = e.exact.chain.states, R = static_cast<std::size_t>(e.o.lag) + 1;
  const std::size_t slot = static_cast<std::size_t>(t) % R;
  e.product_lag.viterbi.step(t, ll.data(), e.product_lag.bp.data() + slot * N,
                             e.product_lag.cut_pred[slot]);
}

std::size_t product_lag_viterbi::state(const engine& e, std::int64_t target) const {
  const std::size_t N = e.exact.chain.states, R = static_cast<std::size_t>(e.o.lag) + 1;
  std::size_t x = e.product_lag.viterbi.best_state();
  for (std::int64_t v = e.seen - 1; v > target; --v) {
    const std::size_t slot = static_cast<std::size_t>(v) % R;
    const std::uint32_t p = e.product_lag.bp[slot * N + x];
    x = p == chain_viterbi::no_pointer ? e.product_lag.cut_pred[slot] : p;
  }
  return x;
}

}  // namespace maherp::runtime::filter_detail
