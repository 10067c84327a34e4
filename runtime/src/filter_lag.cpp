// On-line fixed-lag recognition: the Viterbi recursion over each stream's (label, run length)
// chain advanced with every step, and a traceback of at most `lag` samples through a ring of the
// last lag + 1 samples' back-pointers (docs/filter.md, "Recognition").
#include <algorithm>
#include <cmath>

#include "filter_detail.hpp"

namespace maherp::runtime::filter_detail {

namespace {
double safe_log(double p) { return p > 0 ? std::log(p) : neg_inf; }
}  // namespace

void setup_fixed_lag(engine& e) {
  e.fl_on = !e.product && e.o.lag > 0 && !e.streams.empty();
  if (!e.fl_on) return;
  e.fl_ring = static_cast<std::size_t>(e.o.lag) + 1;
  e.fl.assign(e.streams.size(), {});
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    const std::size_t L = m.label_count();
    auto& v = e.fl[s];
    v.log_g.resize(m.states);
    v.log_q.resize(m.states);
    for (std::size_t j = 0; j < m.states; ++j) {
      v.log_g[j] = safe_log(e.s_g[s][j]);
      v.log_q[j] = safe_log(e.s_q[s][j]);
    }
    v.log_psi.resize(L * (L + 1));
    for (std::size_t k = 0; k < L * (L + 1); ++k) v.log_psi[k] = safe_log(e.s_psi_next[s][k]);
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
    v.bp.assign(e.fl_ring * L, {-1, 0, -1});
    v.ended_since.assign(e.fl_ring, -1);
    v.ended_pred.assign(e.fl_ring, {-1, 0, -1});
  }
}

// delta_t from delta_{t-1} and the evidence at t (`restart`: the record is cut at t, as the
// off-line Viterbi cuts it at a contradiction: every stream starts afresh from `initial`, its
// predecessor the best state at t - 1).
void advance_fixed_lag(engine& e, std::int64_t t, std::span<const double> ll, bool restart) {
  if (!e.fl_on) return;
  const std::size_t R = e.fl_ring;
  const std::size_t slot = static_cast<std::size_t>(t) % R;
  const std::size_t prev_slot = static_cast<std::size_t>(t + static_cast<std::int64_t>(R) - 1) % R;
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    const std::size_t L = m.label_count();
    auto& v = e.fl[s];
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
int fixed_lag_label(const engine& e, std::size_t s, std::int64_t t, std::int64_t target) {
  const stream_model& m = e.streams[s];
  const auto& v = e.fl[s];
  const std::size_t R = e.fl_ring, L = m.label_count();
  (void)t;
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
