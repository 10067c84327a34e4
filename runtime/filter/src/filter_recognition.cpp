// Recognition and prediction over the filter's chain: semi-Markov Viterbi in log space (the MAP
// path of the (label, run length) chain is the MAP segmentation), forward-backward smoothing, and
// the remaining-duration / next-label prediction from the filtered state (docs/filter.md).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "filter_detail.hpp"
#include "kernels.hpp"
#include "maherp/runtime/sampler.hpp"

namespace maherp::runtime {

using filter_detail::engine;
using filter_detail::neg_inf;
using filter_detail::product_chain;
using filter_detail::psi;
using filter_detail::stream_model;
using filter_detail::kernels::back_store_sum;
using filter_detail::kernels::dot;
using filter_detail::kernels::ended_factor;
using filter_detail::kernels::record_shift;
using filter_detail::kernels::scale_store_sum;

// Factorised mode: each stream's own chain, without the cross-stream factor.
std::vector<const product_chain*> filter_detail::chains_of(const engine& e) {
  if (e.product) return {&e.exact.chain};
  if (e.stream_chains.size() != e.streams.size()) {
    e.stream_chains.assign(e.streams.size(), {});
    for (std::size_t s = 0; s < e.streams.size(); ++s)
      filter_detail::build_product_chain(
          *e.t, {&e.streams[s]}, std::numeric_limits<std::size_t>::max(), e.stream_chains[s]);
  }
  std::vector<const product_chain*> out;
  for (const auto& c : e.stream_chains) out.push_back(&c);
  return out;
}

// Restart distribution after a contradiction: every stream starts afresh from `initial`, ended
// streams stay ended (log weights; -inf where impossible).
void filter_detail::restart_log(const product_chain& c, std::vector<double>& out) {
  out.assign(c.states, neg_inf);
  for (std::size_t x = 0; x < c.states; ++x) {
    double w = 0;
    bool ok = true;
    for (std::size_t s = 0; s < c.streams.size() && ok; ++s) {
      const stream_model& m = *c.streams[s];
      const std::size_t j = c.local(x, s);
      if (j == m.ended()) continue;
      if (m.state_run[j] != 1) {
        ok = false;
        continue;
      }
      const double p = m.initial[static_cast<std::size_t>(m.state_label[j])];
      if (!(p > 0)) ok = false;
      w += std::log(p);
    }
    if (ok) out[x] = w;
  }
}

namespace {
using filter_detail::chains_of;
using filter_detail::restart_log;

// The current filtered belief over a chain's states.
// (The caller has made the marginals current, e.g. through run_length_posterior.)
std::vector<double> belief_on(const engine& e, std::size_t k) {
  if (e.product) return e.exact.alpha;
  return e.post.marg[k];
}

// MAP state path over samples 0 .. T-1 (log space); restarted marks where a contradiction broke
// it. The recursion is the fixed-lag recognition's (chain_viterbi); where the path restarted,
// the traceback goes on from the best state before the cut, which the step kept.
std::vector<std::uint32_t> viterbi(const engine& e, const product_chain& c, std::int64_t T,
                                   std::vector<bool>& restarted) {
  const std::size_t N = c.states, LC = e.t->label_count();
  filter_detail::chain_viterbi v;
  v.setup(c);
  std::vector<std::uint32_t> bp(static_cast<std::size_t>(T) * N);
  std::vector<std::uint32_t> cut_pred(static_cast<std::size_t>(T), 0);
  restarted.assign(static_cast<std::size_t>(T), false);
  for (std::int64_t t = 0; t < T; ++t) {
    const auto u = static_cast<std::size_t>(t);
    restarted[u] = v.step(t, e.history.values.data() + u * LC, bp.data() + u * N, cut_pred[u]);
  }
  std::vector<std::uint32_t> path(static_cast<std::size_t>(T), 0);
  if (T == 0) return path;
  std::size_t x = v.best_state();
  for (std::int64_t t = T - 1; t >= 0; --t) {
    const auto u = static_cast<std::size_t>(t);
    path[u] = static_cast<std::uint32_t>(x);
    if (t == 0) break;
    const std::uint32_t p = bp[u * N + x];
    if (p == filter_detail::chain_viterbi::no_pointer) {
      restarted[u] = true;
      x = cut_pred[u];
      continue;
    }
    x = p;
  }
  return path;
}

// Evidence factors exp(loglik - max) of recorded sample t over the chain's states: one exp per
// label and stream (shifted by the stream's largest score), then a product per state.
void factors_at(const engine& e, const product_chain& c, std::int64_t t, std::vector<double>& ll,
                std::vector<double>& f) {
  const std::size_t L = e.t->label_count();
  const double* row = e.history.values.data() + static_cast<std::size_t>(t) * L;
  f.assign(c.states, 1.0);
  for (std::size_t s = 0; s < c.streams.size(); ++s) {
    const stream_model& m = *c.streams[s];
    // Shifted by the largest label score; `ended` (score 0) capped so that it cannot overflow.
    const double shift = record_shift(m.labels, row);
    ll.assign(m.states, 0.0);
    for (std::size_t j = 0; j < m.states; ++j) {
      const int i = m.state_label[j];
      if (i < 0) {
        ll[j] = ended_factor(shift);
        continue;
      }
      const double v = row[static_cast<std::size_t>(m.labels[static_cast<std::size_t>(i)])];
      ll[j] = j > 0 && m.state_label[j - 1] == i ? ll[j - 1] : std::exp(v - shift);
    }
    if (c.streams.size() == 1) {
      std::copy(ll.begin(), ll.end(), f.begin());
      continue;
    }
    for (std::size_t x = 0; x < c.states; ++x) f[x] *= ll[c.local(x, s)];
  }
}

// The normalised forward alpha_t from alpha_{t-1} (`prev`, unused at t = 0), as the filter
// computes it on this chain, with its restart at a contradiction. Sets cut when it restarted and
// ignored when even the restart gave the evidence no mass (then the evidence at t counts as 1).
void forward_at(const engine& e, const product_chain& c, std::int64_t t, const double* prev,
                double* out, std::vector<double>& ll, std::vector<double>& f,
                std::vector<double>& pred, char& cut, char& ignored) {
  const std::size_t N = c.states;
  factors_at(e, c, t, ll, f);
  if (t == 0) {
    pred = c.initial;
  } else {
    std::fill(pred.begin(), pred.end(), 0.0);
    for (std::size_t x = 0; x < N; ++x)
      if (prev[x] != 0)
        for (std::uint64_t k = c.row[x]; k < c.row[x + 1]; ++k)
          pred[c.col[k]] += prev[x] * c.prob[k];
  }
  double total = 0;
  for (std::size_t x = 0; x < N; ++x) total += (out[x] = pred[x] * f[x]);
  cut = ignored = 0;
  if (!(total > 0)) {
    cut = 1;
    std::vector<double> rs;
    restart_log(c, rs);
    total = 0;
    for (std::size_t x = 0; x < N; ++x) total += (out[x] = std::exp(rs[x]) * f[x]);
    if (!(total > 0)) {
      ignored = 1;
      total = 0;
      for (std::size_t x = 0; x < N; ++x) total += (out[x] = std::exp(rs[x]));
    }
  }
  for (std::size_t x = 0; x < N; ++x) out[x] /= total;
}

// Forward-backward over samples 0 .. T-1 with checkpoints every K = ceil(sqrt(T)) samples (the
// forward is recomputed block by block on the way back), so memory is about 2 sqrt(T) x states;
// writes each stream's smoothed rows (labels + ended) into out.
void smoothed_rows(const engine& e, const product_chain& c, std::int64_t T,
                   const std::vector<int>& table_streams, smoothed_marginals& out) {
  const std::size_t N = c.states;
  for (std::size_t s = 0; s < c.streams.size(); ++s)
    out.streams[static_cast<std::size_t>(table_streams[s])].assign(
        static_cast<std::size_t>(T) * (c.streams[s]->label_count() + 1), 0.0);
  if (T <= 0) return;
  const auto K = static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(T))));
  const std::size_t blocks = static_cast<std::size_t>((T + K - 1) / K);
  std::vector<std::vector<double>> checkpoint(blocks, std::vector<double>(N));
  std::vector<char> cut(static_cast<std::size_t>(T), 0), ignored(static_cast<std::size_t>(T), 0);
  std::vector<double> ll, f, pred(N), a(N), b(N);
  for (std::int64_t t = 0; t < T; ++t) {
    forward_at(e, c, t, a.data(), b.data(), ll, f, pred, cut[static_cast<std::size_t>(t)],
               ignored[static_cast<std::size_t>(t)]);
    std::swap(a, b);
    if (t % K == 0) checkpoint[static_cast<std::size_t>(t / K)] = a;
  }
  std::vector<double> block(static_cast<std::size_t>(K) * N), beta(N, 1.0), nb(N), post(N);
  for (std::size_t bi = blocks; bi-- > 0;) {
    const std::int64_t b0 = static_cast<std::int64_t>(bi) * K, b1 = std::min(T, b0 + K);
    std::copy(checkpoint[bi].begin(), checkpoint[bi].end(), block.begin());
    for (std::int64_t t = b0 + 1; t < b1; ++t) {
      char c1 = 0, c2 = 0;
      forward_at(e, c, t, block.data() + static_cast<std::size_t>(t - b0 - 1) * N,
                 block.data() + static_cast<std::size_t>(t - b0) * N, ll, f, pred, c1, c2);
    }
    for (std::int64_t t = b1 - 1; t >= b0; --t) {
      const double* al = block.data() + static_cast<std::size_t>(t - b0) * N;
      double z = 0;
      for (std::size_t x = 0; x < N; ++x) z += (post[x] = al[x] * beta[x]);
      if (z > 0)
        for (double& v : post) v /= z;
      for (std::size_t s = 0; s < c.streams.size(); ++s) {
        const stream_model& m = *c.streams[s];
        const std::size_t W = m.label_count() + 1;
        double* r = out.streams[static_cast<std::size_t>(table_streams[s])].data() +
                    static_cast<std::size_t>(t) * W;
        for (std::size_t x = 0; x < N; ++x) {
          if (post[x] == 0) continue;
          const int i = m.state_label[c.local(x, s)];
          r[i < 0 ? W - 1 : static_cast<std::size_t>(i)] += post[x];
        }
      }
      if (t == 0) break;
      // beta_{t-1}(x) = sum_y P(x -> y) f_t(y) beta_t(y), normalised; cut at restarts.
      if (cut[static_cast<std::size_t>(t)]) {
        std::fill(beta.begin(), beta.end(), 1.0);
        continue;
      }
      factors_at(e, c, t, ll, f);
      if (ignored[static_cast<std::size_t>(t)]) std::fill(f.begin(), f.end(), 1.0);
      double mx = 0;
      for (std::size_t x = 0; x < N; ++x) {
        double v = 0;
        for (std::uint64_t k = c.row[x]; k < c.row[x + 1]; ++k)
          v += c.prob[k] * f[c.col[k]] * beta[c.col[k]];
        nb[x] = v;
        mx = std::max(mx, v);
      }
      if (mx > 0)
        for (double& v : nb) v /= mx;
      std::swap(beta, nb);
    }
  }
}

// The same forward-backward for one stream's own chain (per-stream mode), on the (label, run
// length) structure instead of the sparse matrix: a step reads each label's run-length block
// once (alpha'(l, r + 1) = alpha(l, r) g_l(r), the ending mass sum_r alpha q through the
// L x (L + 1) table p(n | l) psi(l, n, meets)), and the backward is its transpose,
// beta(l, r) = g_l(r) f_l beta'(l, r + 1) + q_l(r) sum_n p(n | l) psi(l, n, meets) f_n beta'(n, 1).
// Forward and backward vectors are kept unnormalised with a scale folded into the next step
// (the smoothed rows are normalised per sample, so the scales cancel). Same numbers as
// smoothed_rows on the stream's chain.
struct stream_pass {
  const stream_model& m;
  const double* g;
  const double* q;
  const double* psi;  // L x (L + 1)
  std::vector<double> f, ending;  // per label: evidence factor, ending mass / backward sum
  std::vector<std::size_t> first_end;  // per label: the first r - 1 with q > 0 (M - 1 at most)
  const std::vector<char>& unit_g;     // per label: g = 1 below the longest run
  double f_end = 1;

  stream_pass(const engine& e, std::size_t k)
      : m(e.streams[k]),
        g(e.kernels[k].g.data()),
        q(e.kernels[k].q.data()),
        psi(e.kernels[k].psi_next.data()),
        f(e.streams[k].label_count()),
        ending(e.streams[k].label_count()),
        first_end(e.streams[k].label_count()),
        unit_g(e.kernels[k].unit_g) {
    for (std::size_t i = 0; i < m.label_count(); ++i) {
      std::size_t r = 0;
      const std::size_t M = static_cast<std::size_t>(m.max_run[i]);
      while (r + 1 < M && !(q[m.offset[i] + r] > 0)) ++r;
      first_end[i] = r;
    }
  }

  // Evidence factors of recorded sample t, as factors_at computes them.
  void factors(const engine& e, std::int64_t t) {
    const double* row = e.history.values.data() + static_cast<std::size_t>(t) * e.t->label_count();
    const double shift = record_shift(m.labels, row);
    for (std::size_t i = 0; i < m.label_count(); ++i)
      f[i] = std::exp(row[static_cast<std::size_t>(m.labels[i])] - shift);
    f_end = ended_factor(shift);
  }
  void unit_factors() {
    std::fill(f.begin(), f.end(), 1.0);
    f_end = 1;
  }

  // out = (prev * scale propagated one step) * f; returns the total.
  double forward(const double* __restrict prev, double scale, double* __restrict out) {
    const std::size_t L = m.label_count();
    double total = 0, to_end = 0;
    for (std::size_t i = 0; i < L; ++i) {
      const std::size_t off = m.offset[i], M = static_cast<std::size_t>(m.max_run[i]);
      const double* __restrict a = prev + off;
      const double* __restrict gi = g + off;
      const double* __restrict qi = q + off;
      double* __restrict o = out + off + 1;
      const double cf = f[i] * scale;
      // r = max (k = M - 1) has g = 0; q = 0 below the first run length that may end.
      const double sum = unit_g[i] ? scale_store_sum<true>(a, gi, cf, o, M - 1)
                                   : scale_store_sum(a, gi, cf, o, M - 1);
      const std::size_t q0 = first_end[i];
      ending[i] = dot(a + q0, qi + q0, M - q0) * scale;
      total += sum;
      to_end += ending[i] * psi[i * (L + 1) + L];
    }
    for (std::size_t n = 0; n < L; ++n) {
      double in = 0;
      for (std::size_t i = 0; i < L; ++i) in += ending[i] * psi[i * (L + 1) + n];
      const double v = in * f[n];
      out[m.offset[n]] = v;
      total += v;
    }
    const double v = (prev[m.ended()] * scale + to_end) * f_end;
    out[m.ended()] = v;
    return total + v;
  }

  // From beta_t (times scale) and f_t: beta_{t-1} unnormalised into nb; returns its sum.
  double backward(const double* __restrict beta, double scale, double* __restrict nb) {
    const std::size_t L = m.label_count();
    const double be = f_end * beta[m.ended()] * scale;
    for (std::size_t i = 0; i < L; ++i) {
      double b = psi[i * (L + 1) + L] * be;
      for (std::size_t n = 0; n < L; ++n)
        b += psi[i * (L + 1) + n] * f[n] * beta[m.offset[n]] * scale;
      ending[i] = b;
    }
    double total = be;
    nb[m.ended()] = be;
    for (std::size_t i = 0; i < L; ++i) {
      const std::size_t off = m.offset[i], M = static_cast<std::size_t>(m.max_run[i]);
      const double* __restrict bi = beta + off + 1;
      const double* __restrict gi = g + off;
      const double* __restrict qi = q + off;
      double* __restrict o = nb + off;
      const double cf = f[i] * scale, B = ending[i];
      const std::size_t q0 = std::min(first_end[i], M - 1);
      // g x b = b where g = 1 (the same as b x g).
      double sum =
          unit_g[i] ? scale_store_sum<true>(bi, gi, cf, o, q0) : scale_store_sum(gi, bi, cf, o, q0);
      sum += back_store_sum(gi + q0, bi + q0, qi + q0, cf, B, o + q0, M - 1 - q0);
      const double x = qi[M - 1] * B;
      o[M - 1] = x;
      total += sum + x;
    }
    return total;
  }
};

// The restart after a contradiction on one stream's chain, as restart_log gives it: initial at
// (l, 1), 1 at `ended`.
void stream_restart_weights(const stream_model& m, double* out) {
  std::fill(out, out + m.states, 0.0);
  for (std::size_t i = 0; i < m.label_count(); ++i)
    if (m.initial[i] > 0) out[m.offset[i]] = m.initial[i];
  out[m.ended()] = 1;
}

// One forward step of the record (the filter's recursion on this chain): out is alpha_t up to
// the returned scale (alpha_t = out * scale), with the restart at a contradiction.
double stream_forward_at(const engine& e, stream_pass& p, const product_chain& c, std::int64_t t,
                         const double* prev, double prev_scale, double* out, char& cut,
                         char& ignored) {
  const stream_model& m = p.m;
  p.factors(e, t);
  double total = 0;
  if (t == 0) {
    for (std::size_t j = 0; j < m.states; ++j) {
      const int i = m.state_label[j];
      total += (out[j] = c.initial[j] * (i < 0 ? p.f_end : p.f[static_cast<std::size_t>(i)]));
    }
  } else {
    total = p.forward(prev, prev_scale, out);
  }
  cut = ignored = 0;
  if (!(total > 0) || !std::isfinite(total)) {
    cut = 1;
    stream_restart_weights(m, out);
    total = 0;
    for (std::size_t j = 0; j < m.states; ++j) {
      const int i = m.state_label[j];
      total += (out[j] *= (i < 0 ? p.f_end : p.f[static_cast<std::size_t>(i)]));
    }
    if (!(total > 0)) {
      ignored = 1;
      stream_restart_weights(m, out);
      total = 0;
      for (std::size_t j = 0; j < m.states; ++j) total += out[j];
    }
  }
  return 1 / total;
}

void smoothed_rows_stream(const engine& e, std::size_t k, const product_chain& c, std::int64_t T,
                          smoothed_marginals& out) {
  const stream_model& m = e.streams[k];
  const std::size_t N = m.states, W = m.label_count() + 1;
  auto& rows = out.streams[k];
  rows.assign(static_cast<std::size_t>(T) * W, 0.0);
  if (T <= 0) return;
  stream_pass p(e, k);
  // The filter's own checkpoints where it kept them over this record without a contradiction
  // (its normalised beliefs are this forward's, up to rounding); else a first forward pass.
  const bool kept =
      e.ckpt.every > 0 && e.contradictions.empty() && e.seen == T &&
      static_cast<std::size_t>((T + e.ckpt.every - 1) / e.ckpt.every) * N <= e.ckpt.values.size();
  const auto K =
      kept ? e.ckpt.every : static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(T))));
  const std::size_t blocks = static_cast<std::size_t>((T + K - 1) / K);
  std::vector<double> checkpoint(kept ? 0 : blocks * N), checkpoint_scale(blocks, 1.0);
  const double* checkpoints = kept ? e.ckpt.values.data() : checkpoint.data();
  std::vector<char> cut(static_cast<std::size_t>(T), 0), ignored(static_cast<std::size_t>(T), 0);
  std::vector<double> a(N), b(N);
  double sa = 1;
  for (std::int64_t t = 0; t < T && !kept; ++t) {
    sa = stream_forward_at(e, p, c, t, a.data(), sa, b.data(), cut[static_cast<std::size_t>(t)],
                           ignored[static_cast<std::size_t>(t)]);
    std::swap(a, b);
    if (t % K == 0) {
      std::copy(a.begin(), a.end(), checkpoint.begin() + static_cast<std::ptrdiff_t>(t / K * N));
      checkpoint_scale[static_cast<std::size_t>(t / K)] = sa;
    }
  }
  // The way back goes through each block of K samples in sub-blocks of J samples whose forward
  // vectors fit in the core's cache (J N doubles of about sub_block_bytes): a first forward
  // pass over the block keeps the vector at every J-th sample, and each sub-block's vectors are
  // recomputed from it on the way back. That is one more forward pass, but the backward reads
  // its vectors from the cache instead of from a K N block in memory. Each forward step depends
  // only on its predecessor and the sample, so the numbers are those of one pass.
  constexpr std::size_t sub_block_bytes = std::size_t{1} << 19;
  const auto J = std::clamp<std::int64_t>(
      static_cast<std::int64_t>(sub_block_bytes / (N * sizeof(double))), 1, K);
  const std::size_t subs = static_cast<std::size_t>((K + J - 1) / J);
  const std::size_t FW = m.label_count() + 1;  // evidence factors of a sample: labels, ended
  std::vector<double> block(static_cast<std::size_t>(J) * N), scale(static_cast<std::size_t>(J));
  std::vector<double> factors(static_cast<std::size_t>(J) * FW);
  std::vector<double> sub(subs > 1 ? subs * N : 0), sub_scale(subs, 1.0);
  std::vector<double> beta(N, 1.0), nb(N);
  double sb = 1;
  for (std::size_t bi = blocks; bi-- > 0;) {
    const std::int64_t b0 = static_cast<std::int64_t>(bi) * K, b1 = std::min(T, b0 + K);
    const double* start = checkpoints + bi * N;
    const std::size_t nsub = static_cast<std::size_t>((b1 - b0 + J - 1) / J);
    if (nsub > 1) {
      // Forward over the block up to its last sub-block's start, keeping each sub-block's first
      // vector and scale.
      std::copy(start, start + N, a.begin());
      sa = checkpoint_scale[bi];
      for (std::int64_t t = b0 + 1; t <= b0 + static_cast<std::int64_t>(nsub - 1) * J; ++t) {
        char c1 = 0, c2 = 0;
        sa = stream_forward_at(e, p, c, t, a.data(), sa, b.data(), c1, c2);
        std::swap(a, b);
        if ((t - b0) % J == 0) {
          const auto at = static_cast<std::size_t>((t - b0) / J);
          std::copy(a.begin(), a.end(), sub.begin() + static_cast<std::ptrdiff_t>(at * N));
          sub_scale[at] = sa;
        }
      }
    }
    for (std::size_t sj = nsub; sj-- > 0;) {
      const std::int64_t s0 = b0 + static_cast<std::int64_t>(sj) * J, s1 = std::min(b1, s0 + J);
      const double* first = sj == 0 ? start : sub.data() + sj * N;
      std::copy(first, first + N, block.begin());
      scale[0] = sj == 0 ? checkpoint_scale[bi] : sub_scale[sj];
      for (std::int64_t t = s0 + 1; t < s1; ++t) {
        char c1 = 0, c2 = 0;
        const std::size_t u = static_cast<std::size_t>(t - s0);
        scale[u] = stream_forward_at(e, p, c, t, block.data() + (u - 1) * N, scale[u - 1],
                                     block.data() + u * N, c1, c2);
        // The backward step at t uses the same factors.
        std::copy(p.f.begin(), p.f.end(), factors.begin() + static_cast<std::ptrdiff_t>(u * FW));
        factors[u * FW + FW - 1] = p.f_end;
      }
      for (std::int64_t t = s1 - 1; t >= s0; --t) {
        const std::size_t u = static_cast<std::size_t>(t - s0);
        const double* al = block.data() + u * N;
        double* r = rows.data() + static_cast<std::size_t>(t) * W;
        double z = 0;
        for (std::size_t i = 0; i < m.label_count(); ++i) {
          const std::size_t off = m.offset[i], M = static_cast<std::size_t>(m.max_run[i]);
          const double s = dot(al + off, beta.data() + off, M);
          r[i] = s;
          z += s;
        }
        r[W - 1] = al[m.ended()] * beta[m.ended()];
        z += r[W - 1];
        if (z > 0 && std::isfinite(z)) {
          const double inv = 1 / z;
          for (std::size_t i = 0; i < W; ++i) r[i] *= inv;
        } else {
          std::fill(r, r + W, 0.0);
        }
        if (t == 0) break;
        if (cut[static_cast<std::size_t>(t)]) {
          std::fill(beta.begin(), beta.end(), 1.0);
          sb = 1;
          continue;
        }
        if (ignored[static_cast<std::size_t>(t)]) {
          p.unit_factors();
        } else if (u > 0) {
          std::copy(factors.begin() + static_cast<std::ptrdiff_t>(u * FW),
                    factors.begin() + static_cast<std::ptrdiff_t>(u * FW + FW - 1), p.f.begin());
          p.f_end = factors[u * FW + FW - 1];
        } else {
          p.factors(e, t);
        }
        const double total = p.backward(beta.data(), sb, nb.data());
        std::swap(beta, nb);
        sb = total > 0 && std::isfinite(total) ? 1 / total : 1;
      }
    }
  }
}

// Memory guard for the offline passes: T x N entries for the product Viterbi's traceback,
// 2 sqrt(T) x N for the checkpointed smoothing.
constexpr double max_offline_entries = 2.0e8;

bool smoothing_fits(const product_chain& c, std::int64_t T) {
  return 2.0 * std::sqrt(static_cast<double>(T) + 1) * static_cast<double>(c.states) <=
         max_offline_entries;
}

std::vector<int> streams_of(const engine& e, std::size_t chain_index) {
  if (e.product) {
    std::vector<int> all;
    for (std::size_t s = 0; s < e.streams.size(); ++s) all.push_back(static_cast<int>(s));
    return all;
  }
  return {static_cast<int>(chain_index)};
}

}  // namespace

smoothed_marginals smooth(const filter& f) {
  const engine& e = filter_detail::engine_of(f);
  smoothed_marginals out;
  out.samples = e.history.recorded;
  out.streams.assign(e.streams.size(), {});
  const auto chains = chains_of(e);
  for (std::size_t k = 0; k < chains.size(); ++k) {
    if (!smoothing_fits(*chains[k], e.history.recorded)) continue;  // too large: left empty
    if (e.product)
      smoothed_rows(e, *chains[k], e.history.recorded, streams_of(e, k), out);
    else
      smoothed_rows_stream(e, k, *chains[k], e.history.recorded, out);
  }
  return out;
}

namespace {

std::vector<recognised_interval> segments_of_path(const product_chain& c,
                                                  const std::vector<std::uint32_t>& path,
                                                  const std::vector<bool>& restarted,
                                                  const std::vector<int>& table_streams) {
  std::vector<recognised_interval> out;
  for (std::size_t s = 0; s < c.streams.size(); ++s)
    filter_detail::path_segments(
        c, s, path, 0, [&](std::size_t t) { return bool(restarted[t]); },
        [&](int label, std::int64_t start, std::int64_t end, bool) {
          out.push_back({label, 0, table_streams[s], start, end, 0.0});
        });
  return out;
}

}  // namespace

namespace {

// The scores of the segment Viterbi over samples T0 .. T0 + T - 1 of stream k: the cumulative
// evidence per label, with the count of -inf apart so differences stay defined; per label
// G(d) = sum_{r < d} log g(r) and log q(d); log(p(n | l) psi(l, n, meets)).
struct segment_scores {
  std::size_t L;
  std::vector<double> cum;
  std::vector<std::int32_t> ninf;
  std::vector<std::vector<double>> G, Q;
  std::vector<double> logt;

  segment_scores(const engine& e, std::size_t k, std::int64_t T0, std::int64_t T)
      : L(e.streams[k].label_count()) {
    const stream_model& m = e.streams[k];
    const std::size_t LC = e.t->label_count();
    cum.assign(static_cast<std::size_t>(T + 1) * L, 0.0);
    ninf.assign(static_cast<std::size_t>(T + 1) * L, 0);
    for (std::int64_t t = 0; t < T; ++t)
      for (std::size_t l = 0; l < L; ++l) {
        const double v = e.history.values[static_cast<std::size_t>(T0 + t) * LC +
                                          static_cast<std::size_t>(m.labels[l])];
        const bool minus_inf = v == neg_inf;
        cum[idx(t + 1, l)] = cum[idx(t, l)] + (minus_inf ? 0.0 : v);
        ninf[idx(t + 1, l)] = ninf[idx(t, l)] + (minus_inf ? 1 : 0);
      }
    G.resize(L);
    Q.resize(L);
    for (std::size_t l = 0; l < L; ++l) {
      const std::size_t M = static_cast<std::size_t>(m.max_run[l]);
      G[l].assign(M + 1, 0.0);
      Q[l].assign(M + 1, neg_inf);
      for (std::size_t d = 1; d <= M; ++d) {
        const std::size_t j = m.offset[l] + d - 1;
        const double q = e.kernels[k].q[j];
        G[l][d] = d == 1
                      ? 0.0
                      : G[l][d - 1] +
                            (e.kernels[k].g[j - 1] > 0 ? std::log(e.kernels[k].g[j - 1]) : neg_inf);
        Q[l][d] = q > 0 ? std::log(q) : neg_inf;
      }
    }
    logt.resize(L * (L + 1));
    for (std::size_t i = 0; i < L; ++i)
      for (std::size_t n = 0; n <= L; ++n) {
        const double p = e.kernels[k].psi_next[i * (L + 1) + n];
        logt[i * (L + 1) + n] = p > 0 ? std::log(p) : neg_inf;
      }
  }
  std::size_t idx(std::int64_t t, std::size_t l) const {
    return static_cast<std::size_t>(t) * L + l;
  }
  // The evidence of label l over samples [a, b) of the piece.
  double evidence(std::size_t l, std::int64_t a, std::int64_t b) const {
    if (ninf[idx(b, l)] != ninf[idx(a, l)]) return neg_inf;
    return cum[idx(b, l)] - cum[idx(a, l)];
  }
};

// The semi-Markov Viterbi over segments for one stream's own chain (per-stream mode), memory
// O(T L) instead of the state path's O(T states): a closed segment (l, s, e) scores
// sum_{r < d} log g_l(r) + log q_l(d) + sum_{u in [s, e)} lambda_u(l) with d = e - s, a transition
// log(p(n | l) psi(l, n, meets)), the open last segment only its continuations (censored). The
// recorded contradictions cut the record into independent pieces (each restarts from `initial`).
std::vector<recognised_interval> segment_viterbi(const engine& e, std::size_t k, std::int64_t T0,
                                                 std::int64_t T1) {
  const stream_model& m = e.streams[k];
  const std::size_t L = m.label_count();
  const std::int64_t T = T1 - T0;
  std::vector<recognised_interval> out;
  if (T <= 0 || L == 0) return out;
  const auto idx = [&](std::int64_t t, std::size_t l) {
    return static_cast<std::size_t>(t) * L + l;
  };
  const segment_scores sc(e, k, T0, T);
  const auto& G = sc.G;
  const auto& Q = sc.Q;
  const auto& logt = sc.logt;
  const auto evidence = [&sc](std::size_t l, std::int64_t a, std::int64_t b) {
    return sc.evidence(l, a, b);
  };
  // V[t][n]: best score of a segment of n starting at t; E[t][l]: of one of l ending at t.
  std::vector<double> V(static_cast<std::size_t>(T + 1) * L, neg_inf), E(V.size(), neg_inf);
  std::vector<std::int32_t> Ed(V.size(), 0), Vl(V.size(), -1);
  for (std::size_t l = 0; l < L; ++l)
    V[idx(0, l)] = m.initial[l] > 0 ? std::log(m.initial[l]) : neg_inf;
  double best_end = neg_inf;
  std::int64_t best_end_t = -1;
  std::size_t best_end_l = 0;
  for (std::int64_t t = 1; t <= T; ++t) {
    for (std::size_t l = 0; l < L; ++l) {
      const auto& d_tab = e.t->labels[static_cast<std::size_t>(m.labels[l])].duration;
      const std::int64_t dmin = std::max(1, d_tab.min);
      const std::int64_t dmax = std::min<std::int64_t>(m.max_run[l], t);
      double best = neg_inf;
      std::int32_t bd = 0;
      for (std::int64_t d = dmin; d <= dmax; ++d) {
        const double v0 = V[idx(t - d, l)];
        if (v0 == neg_inf) continue;
        const double v = v0 + G[l][static_cast<std::size_t>(d)] +
                         Q[l][static_cast<std::size_t>(d)] + evidence(l, t - d, t);
        if (v > best) {
          best = v;
          bd = static_cast<std::int32_t>(d);
        }
      }
      E[idx(t, l)] = best;
      Ed[idx(t, l)] = bd;
    }
    if (t == T) break;
    for (std::size_t n = 0; n < L; ++n) {
      double best = neg_inf;
      std::int32_t bl = -1;
      for (std::size_t l = 0; l < L; ++l) {
        const double v = E[idx(t, l)] + logt[l * (L + 1) + n];
        if (v > best) {
          best = v;
          bl = static_cast<std::int32_t>(l);
        }
      }
      V[idx(t, n)] = best;
      Vl[idx(t, n)] = bl;
    }
    for (std::size_t l = 0; l < L; ++l) {
      const double v = E[idx(t, l)] + logt[l * (L + 1) + L];
      if (v > best_end) {
        best_end = v;
        best_end_t = t;
        best_end_l = l;
      }
    }
  }
  // The end: an open segment (censored) or a stream that ended.
  double best = best_end;
  std::int64_t start = -1;
  std::size_t label = 0;
  for (std::size_t l = 0; l < L; ++l)
    for (std::int64_t d = 1; d <= std::min<std::int64_t>(m.max_run[l], T); ++d) {
      const double v0 = V[idx(T - d, l)];
      if (v0 == neg_inf) continue;
      const double v = v0 + G[l][static_cast<std::size_t>(d)] + evidence(l, T - d, T);
      if (v > best) {
        best = v;
        start = T - d;
        label = l;
      }
    }
  std::int64_t t = T;
  if (start < 0) {
    if (best_end_t < 0) return out;
    t = best_end_t;
    label = best_end_l;
    const std::int32_t d = Ed[idx(t, label)];
    start = t - d;
  }
  // Trace back.
  while (true) {
    out.push_back({m.labels[label], 0, m.stream, T0 + start, T0 + t, 0.0});
    if (start == 0) break;
    const std::int32_t prev = Vl[idx(start, label)];
    if (prev < 0) break;
    t = start;
    label = static_cast<std::size_t>(prev);
    start = t - Ed[idx(t, label)];
  }
  std::reverse(out.begin(), out.end());
  return out;
}

// Segment Viterbi over the whole record, piece by piece between contradictions.
std::vector<recognised_interval> segment_viterbi_all(const engine& e, std::size_t k) {
  std::vector<recognised_interval> out;
  std::int64_t from = 0;
  for (std::int64_t c : e.contradictions) {
    if (c <= from || c >= e.history.recorded) continue;
    auto part = segment_viterbi(e, k, from, c);
    out.insert(out.end(), part.begin(), part.end());
    from = c;
  }
  auto part = segment_viterbi(e, k, from, e.history.recorded);
  out.insert(out.end(), part.begin(), part.end());
  return out;
}

}  // namespace

std::vector<recognised_interval> map_segmentation(const filter& f, bool confidences) {
  const engine& e = filter_detail::engine_of(f);
  const tables& t = *e.t;
  std::vector<recognised_interval> level0;
  const auto chains = chains_of(e);
  smoothed_marginals sm;
  sm.streams.assign(e.streams.size(), {});
  std::vector<char> smoothed(e.streams.size(), 0);
  for (std::size_t k = 0; k < chains.size(); ++k) {
    const product_chain& c = *chains[k];
    const bool fits = static_cast<double>(c.states) * static_cast<double>(e.history.recorded) <=
                      max_offline_entries;
    if (e.product) {
      if (!fits) continue;
      std::vector<bool> restarted;
      const auto path = viterbi(e, c, e.history.recorded, restarted);
      auto segs = segments_of_path(c, path, restarted, streams_of(e, k));
      level0.insert(level0.end(), segs.begin(), segs.end());
    } else {
      auto segs = segment_viterbi_all(e, k);
      level0.insert(level0.end(), segs.begin(), segs.end());
    }
    if (confidences && smoothing_fits(c, e.history.recorded)) {
      if (e.product)
        smoothed_rows(e, c, e.history.recorded, streams_of(e, k), sm);
      else
        smoothed_rows_stream(e, k, c, e.history.recorded, sm);
      for (int s : streams_of(e, k)) smoothed[static_cast<std::size_t>(s)] = 1;
    }
  }
  // Confidence of a segment: the mean smoothed probability of its label over its samples (-1
  // where the smoothing pass would not fit in memory).
  for (auto& r : level0) {
    if (!smoothed[static_cast<std::size_t>(r.stream)]) {
      r.confidence = -1;
      continue;
    }
    const stream_model& m = e.streams[static_cast<std::size_t>(r.stream)];
    const std::size_t W = m.label_count() + 1;
    const auto pos = static_cast<std::size_t>(std::find(m.labels.begin(), m.labels.end(), r.label) -
                                              m.labels.begin());
    const auto& rows = sm.streams[static_cast<std::size_t>(r.stream)];
    double sum = 0;
    for (std::int64_t u = r.start; u < r.end; ++u)
      sum += rows[static_cast<std::size_t>(u) * W + pos];
    r.confidence = sum / static_cast<double>(r.end - r.start);
  }
  // Composite instances: the sampler's search on the MAP timeline; confidence = the smallest
  // confidence among the instance's level-0 descendants.
  sample_result sr;
  std::vector<double> conf;
  for (const auto& r : level0) {
    sr.intervals.push_back({r.label, 0, r.stream, r.start, r.end, {}});
    conf.push_back(r.confidence);
  }
  find_composite_instances(t, sr, sample_options{}.search_budget);
  std::vector<recognised_interval> out = level0;
  for (std::size_t i = level0.size(); i < sr.intervals.size(); ++i) {
    const auto& x = sr.intervals[i];
    double c = 1;
    for (int ch : x.children) c = std::min(c, conf[static_cast<std::size_t>(ch)]);
    conf.push_back(c);
    out.push_back({x.label, x.level, -1, x.start, x.end, c});
  }
  return out;
}

std::vector<int> fixed_lag_labels(const filter& f) {
  const engine& e = filter_detail::engine_of(f);
  std::vector<int> out(e.streams.size(), -1);
  const std::int64_t at = e.history.recorded - 1 - std::max(f.options().lag, 0);
  if (at < 0) return out;
  if (e.lag.on && e.history.recorded == e.seen) {
    // Advanced with every step: a traceback of at most `lag` samples.
    for (std::size_t s = 0; s < e.streams.size(); ++s) out[s] = e.lag.label(e, s, at);
    return out;
  }
  if (e.product_lag.on && e.history.recorded == e.seen) {
    // Exact mode: the product Viterbi advanced with every step, a traceback of `lag` samples.
    const product_chain& c = e.exact.chain;
    const std::size_t x = e.product_lag.state(e, at);
    for (std::size_t s = 0; s < c.streams.size(); ++s) {
      const stream_model& m = *c.streams[s];
      const int i = m.state_label[c.local(x, s)];
      out[static_cast<std::size_t>(m.stream)] =
          i < 0 ? -1 : m.labels[static_cast<std::size_t>(i)];
    }
    return out;
  }
  const auto chains = chains_of(e);
  for (std::size_t k = 0; k < chains.size(); ++k) {
    const product_chain& c = *chains[k];
    if (!e.product) {
      out[k] = -1;
      for (const auto& r : segment_viterbi_all(e, k))
        if (r.start <= at && at < r.end) out[k] = r.label;
      continue;
    }
    if (static_cast<double>(c.states) * static_cast<double>(e.history.recorded) >
        max_offline_entries)
      continue;
    std::vector<bool> restarted;
    const auto path = viterbi(e, c, e.history.recorded, restarted);
    const auto ts = streams_of(e, k);
    for (std::size_t s = 0; s < c.streams.size(); ++s) {
      const stream_model& m = *c.streams[s];
      const int i = m.state_label[c.local(path[static_cast<std::size_t>(at)], s)];
      out[static_cast<std::size_t>(ts[s])] = i < 0 ? -1 : m.labels[static_cast<std::size_t>(i)];
    }
  }
  return out;
}

prediction predict(const filter& f, std::int64_t horizon) {
  const engine& e = filter_detail::engine_of(f);
  const tables& t = *e.t;
  prediction out;
  out.streams.resize(e.streams.size());
  if (e.seen == 0) return out;
  const auto chains = chains_of(e);
  for (std::size_t k = 0; k < chains.size(); ++k) {
    const product_chain& c = *chains[k];
    const auto ts = streams_of(e, k);
    (void)f.run_length_posterior(0);  // makes the marginals current
    const std::vector<double> belief = belief_on(e, k);
    for (std::size_t s = 0; s < c.streams.size(); ++s) {
      const stream_model& m = *c.streams[s];
      auto& sp = out.streams[static_cast<std::size_t>(ts[s])];
      sp.remaining.assign(static_cast<std::size_t>(m.max_duration), 0.0);
      sp.next_label.assign(m.label_count() + 1, 0.0);
      // Propagate the mass whose current segment of stream s is still open; what flows through
      // an event ending it goes to remaining[k] and to the next label.
      std::vector<double> v = belief, nv(c.states);
      for (std::size_t x = 0; x < c.states; ++x)
        if (m.state_label[c.local(x, s)] < 0) v[x] = 0;
      for (int step = 0; step < m.max_duration; ++step) {
        std::fill(nv.begin(), nv.end(), 0.0);
        double alive = 0;
        for (std::size_t x = 0; x < c.states; ++x) {
          const double a = v[x];
          if (a == 0) continue;
          const std::size_t jx = c.local(x, s);
          for (std::uint64_t q = c.row[x]; q < c.row[x + 1]; ++q) {
            const std::size_t y = c.col[q];
            const std::size_t jy = c.local(y, s);
            const double p = a * c.prob[q];
            if (jy == jx + 1 && m.state_label[jy] == m.state_label[jx]) {
              nv[y] += p;
              alive += p;
            } else {
              sp.remaining[static_cast<std::size_t>(step)] += p;
              const int n = m.state_label[jy];
              sp.next_label[n < 0 ? m.label_count() : static_cast<std::size_t>(n)] += p;
            }
          }
        }
        std::swap(v, nv);
        if (!(alive > 0)) break;
      }
      // Conditioned on the stream being active (and on the chain not reaching a dead end).
      double z = 0;
      for (double p : sp.remaining) z += p;
      if (z > 0) {
        for (double& p : sp.remaining) p /= z;
        for (double& p : sp.next_label) p /= z;
      }
    }
  }
  // Most probable intervals over (t, t + horizon]: per stream, the current segment to the mode of
  // its remaining duration, then the most probable next label with its most probable duration,
  // and so on (greedy); confidence is the product of the probabilities chosen.
  const std::int64_t now = e.seen - 1;
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    const auto& sp = out.streams[s];
    const auto lp = f.label_posterior(static_cast<int>(s));
    if (lp.empty()) continue;
    const auto cur = static_cast<std::size_t>(std::max_element(lp.begin(), lp.end()) - lp.begin());
    // Nothing to predict for a stream that has more likely ended than not.
    if (!(f.stream_ended_probability(static_cast<int>(s)) < 0.5)) continue;
    const auto kr = static_cast<std::size_t>(
        std::max_element(sp.remaining.begin(), sp.remaining.end()) - sp.remaining.begin());
    double conf = lp[cur] * sp.remaining[kr];
    std::int64_t end = now + 1 + static_cast<std::int64_t>(kr);
    if (kr > 0)
      out.intervals.push_back(
          {m.labels[cur], 0, static_cast<int>(s), now + 1, std::min(end, now + 1 + horizon), conf});
    auto nl = static_cast<std::size_t>(
        std::max_element(sp.next_label.begin(), sp.next_label.end()) - sp.next_label.begin());
    double pn = sp.next_label[nl];
    while (end < now + 1 + horizon && nl < m.label_count()) {
      conf *= pn;
      const auto& d = t.labels[static_cast<std::size_t>(m.labels[nl])].duration;
      const auto kd =
          static_cast<std::size_t>(std::max_element(d.pmf.begin(), d.pmf.end()) - d.pmf.begin());
      conf *= d.pmf[kd];
      const std::int64_t len = d.min + static_cast<std::int64_t>(kd);
      out.intervals.push_back({m.labels[nl], 0, static_cast<int>(s), end,
                               std::min(end + len, now + 1 + horizon), conf});
      end += len;
      // The next label after nl: the transition row weighted by psi(nl, n, meets).
      const std::size_t L = m.label_count();
      double best = -1;
      std::size_t bn = L;
      double row = 0;
      for (std::size_t n = 0; n <= L; ++n) {
        double w = m.transition[nl * (L + 1) + n];
        if (n < L) w *= psi(t, m.labels[nl], m.labels[n], allen::basic::meets);
        row += w;
        if (w > best) {
          best = w;
          bn = n;
        }
      }
      pn = row > 0 ? best / row : 0;
      nl = bn;
    }
  }
  return out;
}

}  // namespace maherp::runtime
