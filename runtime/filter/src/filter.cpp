// The recursive filter: mode choice, the per-stream semi-Markov forward (single stream exact,
// several streams factorised with mean-field cross-stream psi), the product-state forward of
// exact mode, contradiction recovery and the beliefs it exposes (docs/filter.md).
#include "maherp/runtime/filter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "filter_detail.hpp"
#include "kernels.hpp"

namespace maherp::runtime {

using filter_detail::engine;
using filter_detail::neg_inf;
using filter_detail::psi;
using filter_detail::stream_model;
using filter_detail::kernels::continue_sum;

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

using filter_detail::cross_pair;

void init_engine(engine& e, const tables& t, const filter_options& o) {
  e.t = &t;
  e.o = o;
  e.streams.clear();
  for (std::size_t s = 0; s < t.streams.size(); ++s)
    e.streams.push_back(filter_detail::make_stream_model(t, static_cast<int>(s)));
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
                filter_detail::build_product_chain(t, all, max_chain_entries, e.chain);
    if (!e.product) {
      e.mode = filter_mode::factorised;
      e.chain = {};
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

  if (e.product) {
    const std::size_t N = e.chain.states;
    e.alpha.assign(N, 0.0);
    e.next.assign(N, 0.0);
    if (e.chain.has_dead_ends) {
      e.z.assign(N, 0.0);
      e.znext.assign(N, 0.0);
    }
    e.local_evidence.resize(S);
    for (std::size_t s = 0; s < S; ++s) e.local_evidence[s].assign(e.streams[s].states, 0.0);
  } else {
    e.s_alpha.resize(S);
    e.s_next.resize(S);
    e.s_z.resize(S);
    e.s_znext.resize(S);
    e.s_psi_next.resize(S);
    e.s_g.resize(S);
    e.s_q.resize(S);
    e.s_inv_c.resize(S);
    e.s_unit_g.resize(S);
    e.s_f.resize(S);
    e.s_scale.assign(S, 1.0);
    e.s_label_mass.resize(S);
    e.s_can_end.assign(S, 0);
    e.s_cont.resize(S);
    e.s_endw.resize(S);
    e.s_newf.resize(S);
    e.s_end_mass.resize(S);
    e.cross_c.resize(S);
    e.cross_e.resize(S);
    e.s_dead_ends = false;
    for (std::size_t s = 0; s < S; ++s) {
      const stream_model& m = e.streams[s];
      const std::size_t L = m.label_count();
      e.s_alpha[s].assign(m.states, 0.0);
      e.s_next[s].assign(m.states, 0.0);
      e.s_psi_next[s].assign(L * (L + 1), 0.0);
      for (std::size_t i = 0; i < L; ++i)
        for (std::size_t n = 0; n <= L; ++n) {
          const double p = m.transition[i * (L + 1) + n];
          e.s_psi_next[s][i * (L + 1) + n] =
              n == L ? p : p * psi(t, m.labels[i], m.labels[n], allen::basic::meets);
        }
      // g = (1 - h) Xc / W and q = h Xe / W per local state, W = (1 - h) Xc + h Xe c_i.
      e.s_cont[s].assign(m.states, 0.0);
      e.s_endw[s].assign(m.states, 0.0);
      e.s_newf[s].assign(L, 1.0);
      e.s_end_mass[s].assign(L, 0.0);
      e.cross_c[s].assign(L * (static_cast<std::size_t>(m.max_duration) + 2), 0.0);
      e.cross_e[s].assign(L * (static_cast<std::size_t>(m.max_duration) + 2), 0.0);
      e.s_g[s].assign(m.states, 0.0);
      e.s_q[s].assign(m.states, 0.0);
      e.s_inv_c[s].assign(L, 0.0);
      e.s_unit_g[s].assign(L, 0);
      e.s_f[s].assign(L, 0.0);
      e.s_label_mass[s].assign(L, 0.0);
      for (std::size_t i = 0; i < L; ++i) {
        double c = 0;
        for (std::size_t n = 0; n <= L; ++n) c += e.s_psi_next[s][i * (L + 1) + n];
        if (!(c > 0)) e.s_dead_ends = true;
        if (c > 0) e.s_inv_c[s][i] = 1 / c;
        if (e.s_psi_next[s][i * (L + 1) + L] > 0) e.s_can_end[s] = 1;
        for (int r = 1; r <= m.max_run[i]; ++r) {
          const std::size_t j = m.offset[i] + static_cast<std::size_t>(r - 1);
          const double h = m.hazard[j], W = (1 - h) + h * c;
          if (W > 0) {
            e.s_g[s][j] = (1 - h) / W;
            e.s_q[s][j] = h / W;
          }
        }
        const double* gi = e.s_g[s].data() + m.offset[i];
        e.s_unit_g[s][i] =
            std::all_of(gi, gi + (m.max_run[i] - 1), [](double g) { return g == 1.0; }) ? 1 : 0;
      }
    }
    // Factorised: the survival Z_t comes from a second mean-field recursion with zero evidence,
    // run where a dead end is possible (a same-stream or cross-stream psi of 0).
    e.f_survival = S > 1 && e.s_dead_ends;
    if (S > 1) e.s_dead_ends = false;
    e.cross_pairs.assign(S * S, {});
    for (std::size_t s = 0; s < S && S > 1; ++s)
      for (std::size_t u = 0; u < S; ++u) {
        if (u == s) continue;
        const stream_model& m = e.streams[s];
        const stream_model& other = e.streams[u];
        const std::size_t Lo = other.label_count();
        auto& v = e.cross_pairs[s * S + u];
        for (std::size_t a = 0; a < m.label_count(); ++a)
          for (std::size_t l = 0; l < Lo; ++l) {
            const int la = m.labels[a], lb = other.labels[l];
            cross_pair cp{};
            cp.c_over = psi(t, lb, la, allen::basic::overlaps);
            cp.c_starts = psi(t, lb, la, allen::basic::starts);
            cp.c_during = psi(t, lb, la, allen::basic::during);
            cp.e_over = psi(t, la, lb, allen::basic::overlaps);
            cp.e_starts = psi(t, la, lb, allen::basic::starts);
            cp.e_during = psi(t, la, lb, allen::basic::during);
            cp.e_fby = psi(t, la, lb, allen::basic::finished_by);
            cp.e_equals = psi(t, la, lb, allen::basic::equals);
            cp.e_fin = psi(t, la, lb, allen::basic::finishes);
            cp.meets_new = psi(t, lb, la, allen::basic::meets);
            double mm = other.transition[l * (Lo + 1) + Lo];
            for (std::size_t n = 0; n < Lo; ++n)
              mm += other.transition[l * (Lo + 1) + n] *
                    psi(t, la, other.labels[n], allen::basic::meets);
            cp.m = mm;
            cp.trivial = cp.c_over == 1 && cp.c_starts == 1 && cp.c_during == 1 && cp.e_over == 1 &&
                         cp.e_starts == 1 && cp.e_during == 1 && cp.e_fby == 1 &&
                         cp.e_equals == 1 && cp.e_fin == 1 && std::abs(mm - 1) < 1e-15;
            if (!cp.trivial &&
                (cp.c_over == 0 || cp.c_starts == 0 || cp.c_during == 0 || cp.e_over == 0 ||
                 cp.e_starts == 0 || cp.e_during == 0 || cp.e_fby == 0 || cp.e_equals == 0 ||
                 cp.e_fin == 0 || cp.meets_new == 0))
              e.f_survival = true;
            v.push_back(cp);
          }
      }
    if (e.s_dead_ends || e.f_survival)
      for (std::size_t s = 0; s < S; ++s) {
        e.s_z[s].assign(e.streams[s].states, 0.0);
        e.s_znext[s].assign(e.streams[s].states, 0.0);
      }
    if (e.f_survival) {
      e.z_marg.resize(S);
      e.z_cont.resize(S);
      e.z_endw.resize(S);
      e.z_newf.resize(S);
      for (std::size_t s = 0; s < S; ++s) {
        e.z_marg[s].assign(e.streams[s].states, 0.0);
        e.z_cont[s].assign(e.streams[s].states, 0.0);
        e.z_endw[s].assign(e.streams[s].states, 0.0);
        e.z_newf[s].assign(e.streams[s].label_count(), 1.0);
      }
    }
  }
  e.marg.resize(S);
  e.label_post.resize(S);
  e.run_post.resize(S);
  for (std::size_t s = 0; s < S; ++s) {
    e.marg[s].assign(e.streams[s].states, 0.0);
    e.label_post[s].assign(e.streams[s].label_count(), 0.0);
    e.run_post[s].assign(static_cast<std::size_t>(e.streams[s].max_duration), 0.0);
  }
  e.end_now.assign(S, 0.0);
  e.ended.assign(S, 0.0);
  e.comp_active.resize(t.levels.size());
  e.comp_error.resize(t.levels.size());
  e.comp_projected.resize(t.levels.size());
  for (std::size_t h = 0; h < t.levels.size(); ++h) {
    e.comp_projected[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), std::nan(""));
    e.comp_active[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), 0.0);
    e.comp_error[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), 0.0);
    e.comp_projected_error.resize(t.levels.size());
    e.comp_projected_error[h].assign(h == 0 ? 0 : t.levels[h].labels.size(), 0.0);
  }
  e.comp_start.assign(t.composites.size(), -1);
  e.comp_exact.assign(t.composites.size(), 0);
  for (std::size_t c = 0; c < t.composites.size(); ++c) {
    const auto& ct = t.composites[c];
    bool level0 = ct.level == 1 && ct.slots.size() == 1;
    if (level0)
      for (int l : ct.slots[0].labels)
        level0 = level0 && t.labels[static_cast<std::size_t>(l)].level == 0;
    e.comp_exact[c] = level0 ? 1 : 0;
  }
  e.history.assign(static_cast<std::size_t>(std::max<std::int64_t>(o.history, 0)) * t.label_count(),
                   0.0);
  e.scratch.assign(t.label_count(), 0.0);
  e.neutral.assign(t.label_count(), 0.0);
  filter_detail::setup_composite_monte_carlo(e);
  filter_detail::setup_composite_projection(e);
  filter_detail::setup_fixed_lag(e);
  filter_detail::setup_fixed_lag_smoothing(e);
  filter_detail::setup_product_viterbi(e);
  e.ckpt_every = 0;
  e.ckpt.clear();
  if (o.smoothing_checkpoints && !e.product && S == 1 && o.history > 0) {
    e.ckpt_every =
        static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(o.history))));
    const auto blocks = static_cast<std::size_t>((o.history + e.ckpt_every - 1) / e.ckpt_every);
    e.ckpt.assign(blocks * e.streams[0].states, 0.0);
  }
  e.contradictions.reserve(4096);  // recorded without allocating; later ones are counted only
  e.contradiction_log.reserve(4096);
}

void reset_engine(engine& e) {
  e.seen = 0;
  e.log_evidence = 0;
  e.log_survival = 0;
  e.step_log_normaliser = 0;
  e.recorded = 0;
  e.last_cut = 0;
  e.fls_dirty = true;
  std::fill(e.step_cut.begin(), e.step_cut.end(), 0);
  e.contradictions.clear();
  e.contradiction_log.clear();
}

// Per stream: the shift making the largest evidence factor 1 (labels' lambda, and 0 for `ended`
// when the stream may have ended), and the factors exp(lambda - shift).
double evidence_shift(const stream_model& m, std::span<const double> ll, bool ended_possible) {
  double shift = ended_possible ? 0.0 : neg_inf;
  for (int l : m.labels) shift = std::max(shift, ll[static_cast<std::size_t>(l)]);
  return shift;
}

// --- product mode --------------------------------------------------------------------------

// alpha (normalised) times the chain's transition matrix into out; returns nothing: dead-end
// mass simply disappears.
void propagate(const filter_detail::product_chain& c, const std::vector<double>& in,
               std::vector<double>& out) {
  std::fill(out.begin(), out.end(), 0.0);
  for (std::size_t x = 0; x < c.states; ++x) {
    const double a = in[x];
    if (a == 0) continue;
    for (std::uint64_t k = c.row[x]; k < c.row[x + 1]; ++k) out[c.col[k]] += a * c.prob[k];
  }
}

void product_marginals(engine& e, const std::vector<double>& v) {
  const auto& c = e.chain;
  for (auto& m : e.marg) std::fill(m.begin(), m.end(), 0.0);
  const std::size_t S = c.streams.size();
  for (std::size_t x = 0; x < c.states; ++x) {
    const double a = v[x];
    if (a == 0) continue;
    std::size_t rest = x;
    for (std::size_t s = 0; s < S; ++s) {
      const std::size_t n = c.streams[s]->states;
      e.marg[s][rest % n] += a;
      rest /= n;
    }
  }
}

// Applies the evidence to e.alpha (a predictive distribution); returns the normaliser's log, or
// -inf when every state has zero mass.
double product_update(engine& e, std::span<const double> ll) {
  const auto& c = e.chain;
  const std::size_t S = c.streams.size();
  product_marginals(e, e.alpha);
  double shift_sum = 0;
  for (std::size_t s = 0; s < S; ++s) {
    const stream_model& m = *c.streams[s];
    const bool ended_possible = e.marg[s][m.ended()] > 0;
    const double shift = evidence_shift(m, ll, ended_possible);
    if (shift == neg_inf) return neg_inf;
    shift_sum += shift;
    auto& f = e.local_evidence[s];
    for (std::size_t j = 0; j < m.states; ++j) {
      const int i = m.state_label[j];
      const double lam =
          i < 0 ? 0.0 : ll[static_cast<std::size_t>(m.labels[static_cast<std::size_t>(i)])];
      f[j] = std::exp(lam - shift);
    }
  }
  double total = 0;
  for (std::size_t x = 0; x < c.states; ++x) {
    double a = e.alpha[x];
    if (a != 0) {
      std::size_t rest = x;
      for (std::size_t s = 0; s < S; ++s) {
        const std::size_t n = c.streams[s]->states;
        a *= e.local_evidence[s][rest % n];
        rest /= n;
      }
    }
    e.next[x] = a;
    total += a;
  }
  // A contradiction leaves the predictive belief in alpha for the restart.
  if (!(total > 0) || !std::isfinite(total)) return neg_inf;
  std::swap(e.alpha, e.next);
  const double inv = 1 / total;
  for (double& a : e.alpha) a *= inv;
  return std::log(total) + shift_sum;
}

// The restart after a contradiction: streams that had ended (with the predictive probability
// of having ended) stay ended, every other stream starts afresh from its initial distribution.
void product_restart(engine& e) {
  const auto& c = e.chain;
  const std::size_t S = c.streams.size();
  product_marginals(e, e.alpha);
  std::vector<double>& p = e.next;  // scratch of the right size
  for (std::size_t x = 0; x < c.states; ++x) {
    double w = 1;
    std::size_t rest = x;
    for (std::size_t s = 0; s < S && w > 0; ++s) {
      const stream_model& m = *c.streams[s];
      const std::size_t j = rest % m.states;
      rest /= m.states;
      double mass = 0;
      for (double a : e.marg[s]) mass += a;
      const double pe = mass > 0 ? e.marg[s][m.ended()] / mass : 0.0;
      if (j == m.ended())
        w *= pe;
      else if (m.state_run[j] == 1)
        w *= (1 - pe) * m.initial[static_cast<std::size_t>(m.state_label[j])];
      else
        w = 0;
    }
    p[x] = w;
  }
  std::swap(e.alpha, e.next);
}

// --- per-stream mode -----------------------------------------------------------------------

// Mean-field cross-stream factors of every stream from the other streams' beliefs at t - 1
// (docs/filter.md, "Factorised mode"): Xc, Xe per local state, Y per label of new segments.
void cross_factors(engine& e) {
  const std::size_t S = e.streams.size();
  // Prefix sums of continuing (beta (1 - h)) and ending (beta h) mass per label and run length.
  for (std::size_t u = 0; u < S; ++u) {
    const stream_model& m = e.streams[u];
    const std::size_t W = static_cast<std::size_t>(m.max_duration) + 2;
    auto& pc = e.cross_c[u];
    auto& pe = e.cross_e[u];
    std::fill(pc.begin(), pc.end(), 0.0);
    std::fill(pe.begin(), pe.end(), 0.0);
    for (std::size_t i = 0; i < m.label_count(); ++i) {
      double sc = 0, se = 0;
      // pc[i*W + r] = sum over r' < r; r = 1 .. max_duration + 1
      for (int r = 1; r <= m.max_duration; ++r) {
        pc[i * W + static_cast<std::size_t>(r)] = sc;
        pe[i * W + static_cast<std::size_t>(r)] = se;
        if (r <= m.max_run[i]) {
          const std::size_t j = m.offset[i] + static_cast<std::size_t>(r - 1);
          const double b = e.marg[u][j];
          sc += b * (1 - m.hazard[j]);
          se += b * m.hazard[j];
        }
      }
      pc[i * W + W - 1] = sc;
      pe[i * W + W - 1] = se;
    }
  }
  for (std::size_t s = 0; s < S; ++s) {
    const stream_model& m = e.streams[s];
    auto& xc = e.s_cont[s];
    auto& xe = e.s_endw[s];
    auto& y = e.s_newf[s];
    std::fill(xc.begin(), xc.end(), 1.0);
    std::fill(xe.begin(), xe.end(), 1.0);
    std::fill(y.begin(), y.end(), 1.0);
    for (std::size_t u = 0; u < S; ++u) {
      if (u == s) continue;
      const stream_model& o = e.streams[u];
      const std::size_t W = static_cast<std::size_t>(o.max_duration) + 2;
      const auto& pc = e.cross_c[u];
      const auto& pe = e.cross_e[u];
      const std::size_t Lo = o.label_count();
      const auto& pairs = e.cross_pairs[s * S + u];
      for (std::size_t n = 0; n < m.label_count(); ++n) {
        double loss = 0;
        for (std::size_t l = 0; l < Lo; ++l)
          loss += pe[l * W + W - 1] * (1 - pairs[n * Lo + l].meets_new);
        y[n] *= std::max(0.0, 1 - loss);
      }
      for (std::size_t a = 0; a < m.label_count(); ++a) {
        for (std::size_t l = 0; l < Lo; ++l) {
          const cross_pair& cp = pairs[a * Lo + l];
          if (cp.trivial) continue;
          const double ctot = pc[l * W + W - 1], etot = pe[l * W + W - 1];
          for (int r = 1; r <= m.max_run[a]; ++r) {
            const std::size_t j = m.offset[a] + static_cast<std::size_t>(r - 1);
            const std::size_t rr = static_cast<std::size_t>(std::min(r, o.max_duration + 1));
            const double c_lt = pc[l * W + rr];
            const double e_lt = pe[l * W + rr];
            const double c_le = r <= o.max_duration ? pc[l * W + rr + 1] : c_lt;
            const double e_le = r <= o.max_duration ? pe[l * W + rr + 1] : e_lt;
            const double c_eq = c_le - c_lt, e_eq = e_le - e_lt;
            const double c_gt = ctot - c_le, e_gt = etot - e_le;
            // Loss against psi = 1 everywhere (the other stream's mass sums to 1).
            const double lc =
                e_gt * (1 - cp.c_over) + e_eq * (1 - cp.c_starts) + e_lt * (1 - cp.c_during);
            const double le = c_lt * (1 - cp.e_over) + c_eq * (1 - cp.e_starts) +
                              c_gt * (1 - cp.e_during) + (e_lt + e_eq + e_gt) -
                              cp.m * (e_lt * cp.e_fby + e_eq * cp.e_equals + e_gt * cp.e_fin);
            xc[j] -= lc;
            xe[j] -= le;
          }
        }
      }
    }
    for (double& v : xc) v = std::max(v, 0.0);
    for (double& v : xe) v = std::max(v, 0.0);
  }
}

// One stream's predictive step (t - 1 -> t) from the normalised posterior `a` into `out`, using
// the precomputed or cross-stream factors. Returns nothing; mass of dead ends disappears.
void stream_predict(const stream_model& m, const std::vector<double>& psi_next,
                    const std::vector<double>& xc, const std::vector<double>& xe,
                    const std::vector<double>& y, bool cross, const double* a, double* out,
                    double* end_mass) {
  const std::size_t L = m.label_count();
  double to_end = 0;
  for (std::size_t i = 0; i < L; ++i) {
    // c_i = sum_n p(n | i) psi(i, n, meets) Y(n) + p(end | i)
    const double* pn = psi_next.data() + i * (L + 1);
    double c = pn[L];
    for (std::size_t n = 0; n < L; ++n) c += pn[n] * y[n];
    const std::size_t off = m.offset[i];
    const std::size_t M = static_cast<std::size_t>(m.max_run[i]);
    const double* h = m.hazard.data() + off;
    const double* ai = a + off;
    double* oi = out + off;
    double ending = 0;
    oi[0] = 0;
    if (!cross) {
      for (std::size_t k = 0; k < M; ++k) {
        const double hk = h[k];
        const double W = (1 - hk) + hk * c;
        if (!(W > 0)) {
          if (k + 1 < M) oi[k + 1] = 0;
          continue;
        }
        const double inv = 1 / W;
        ending += ai[k] * hk * inv;
        if (k + 1 < M) oi[k + 1] = ai[k] * (1 - hk) * inv;
      }
    } else {
      const double* xci = xc.data() + off;
      const double* xei = xe.data() + off;
      for (std::size_t k = 0; k < M; ++k) {
        const double hk = h[k];
        const double wc = (1 - hk) * xci[k], we = hk * xei[k];
        const double W = wc + we * c;
        if (!(W > 0)) {
          if (k + 1 < M) oi[k + 1] = 0;
          continue;
        }
        const double inv = 1 / W;
        ending += ai[k] * we * inv;
        if (k + 1 < M) oi[k + 1] = ai[k] * wc * inv;
      }
    }
    end_mass[i] = ending;
    to_end += ending * pn[L];
  }
  for (std::size_t n = 0; n < L; ++n) {
    double in = 0;
    for (std::size_t i = 0; i < L; ++i) in += end_mass[i] * psi_next[i * (L + 1) + n];
    out[m.offset[n]] = in * y[n];
  }
  out[m.ended()] = a[m.ended()] + to_end;
}

}  // namespace

namespace {

// --- the fast single-stream kernel ---------------------------------------------------------
// g = (1 - h) / W and q = h / W precomputed per local state (no cross factors), so a step is
// one pass of two multiplications per (label, run length) and an L x L product; `scale`
// multiplies the input (the previous normaliser folded in) and f the label's evidence factor.
void fast_step(const stream_model& m, const std::vector<double>& psi_next, const double* g,
               const double* q, const double* a, double* out, double* end_mass) {
  const std::size_t L = m.label_count();
  double to_end = 0;
  for (std::size_t i = 0; i < L; ++i) {
    const std::size_t off = m.offset[i];
    const std::size_t M = static_cast<std::size_t>(m.max_run[i]);
    const double* __restrict ai = a + off;
    const double* __restrict gi = g + off;
    const double* __restrict qi = q + off;
    double* __restrict oi = out + off + 1;
    double e0 = 0, e1 = 0;
    std::size_t k = 0;
    for (; k + 2 < M; k += 2) {
      oi[k] = ai[k] * gi[k];
      oi[k + 1] = ai[k + 1] * gi[k + 1];
      e0 += ai[k] * qi[k];
      e1 += ai[k + 1] * qi[k + 1];
    }
    for (; k + 1 < M; ++k) {
      oi[k] = ai[k] * gi[k];
      e0 += ai[k] * qi[k];
    }
    e1 += ai[M - 1] * qi[M - 1];  // r = max ends with certainty (or is a dead end)
    end_mass[i] = e0 + e1;
    to_end += end_mass[i] * psi_next[i * (L + 1) + L];
  }
  for (std::size_t n = 0; n < L; ++n) {
    double in = 0;
    for (std::size_t i = 0; i < L; ++i) in += end_mass[i] * psi_next[i * (L + 1) + n];
    out[m.offset[n]] = in;
  }
  out[m.ended()] = a[m.ended()] + to_end;
}

// The single-stream step fused with the evidence: from the unnormalised belief `a` (times
// `scale` it is normalised) to the unnormalised posterior `out`, in one pass over (label, run
// length). The mass ending from (i, r) is a q = a (1 - g) / c_i, since (1 - h) / W + h c_i / W = 1,
// so only g is read: per element two multiplications and two additions. Returns the total.
double fused_step(const stream_model& m, const std::vector<double>& psi_next, const double* g,
                  const char* unit_g, const double* inv_c, const double* f, double f_end,
                  double scale, const double* a, double* out, double* end_mass,
                  double* label_mass) {
  const std::size_t L = m.label_count();
  double total = 0, to_end = 0;
  for (std::size_t i = 0; i < L; ++i) {
    const std::size_t off = m.offset[i];
    const std::size_t M = static_cast<std::size_t>(m.max_run[i]);
    const double cf = f[i] * scale;
    // r = max (k = M - 1) has g = 0: all of its mass ends.
    const double G = unit_g[i] ? continue_sum<true>(a + off, g + off, cf, out + off + 1, M - 1)
                               : continue_sum<false>(a + off, g + off, cf, out + off + 1, M - 1);
    // The label's mass A (kept from the previous step) minus what continues is what ends.
    const double A = label_mass[i];
    label_mass[i] = G * cf;
    total += G * cf;
    const double ending = std::max(A - G, 0.0) * inv_c[i] * scale;
    end_mass[i] = ending;
    to_end += ending * psi_next[i * (L + 1) + L];
  }
  for (std::size_t n = 0; n < L; ++n) {
    double in = 0;
    for (std::size_t i = 0; i < L; ++i) in += end_mass[i] * psi_next[i * (L + 1) + n];
    const double v = in * f[n];
    out[m.offset[n]] = v;
    label_mass[n] += v;
    total += v;
  }
  const double e = (a[m.ended()] * scale + to_end) * f_end;
  out[m.ended()] = e;
  return total + e;
}

// The mass of each label's block of a (after a step that did not keep it up to date).
void refresh_label_mass(const stream_model& m, const std::vector<double>& a, double* label_mass) {
  for (std::size_t i = 0; i < m.label_count(); ++i) {
    double sum = 0;
    for (int r = 0; r < m.max_run[i]; ++r) sum += a[m.offset[i] + static_cast<std::size_t>(r)];
    label_mass[i] = sum;
  }
}

// Multiplies one stream's predictive distribution by the evidence; returns log of the
// normaliser (shift included) and normalises, or -inf when nothing has mass.
double stream_update(const stream_model& m, std::span<const double> ll, std::vector<double>& a) {
  const bool ended_possible = a[m.ended()] > 0;
  const double shift = evidence_shift(m, ll, ended_possible);
  if (shift == neg_inf) return neg_inf;
  // The total first, so that a contradiction leaves the predictive belief untouched.
  double total = a[m.ended()] * std::exp(-shift);
  for (std::size_t i = 0; i < m.label_count(); ++i) {
    const double f = std::exp(ll[static_cast<std::size_t>(m.labels[i])] - shift);
    const double* ai = a.data() + m.offset[i];
    double sum = 0;
    for (int k = 0; k < m.max_run[i]; ++k) sum += ai[k];
    total += sum * f;
  }
  if (!(total > 0) || !std::isfinite(total)) return neg_inf;
  const double inv = 1 / total;
  for (std::size_t i = 0; i < m.label_count(); ++i) {
    const double f = std::exp(ll[static_cast<std::size_t>(m.labels[i])] - shift) * inv;
    double* ai = a.data() + m.offset[i];
    for (int k = 0; k < m.max_run[i]; ++k) ai[k] *= f;
  }
  a[m.ended()] *= std::exp(-shift) * inv;
  return std::log(total) + shift;
}

// A stream restarted from its initial distribution, keeping the predictive mass of `ended`.
void stream_restart(const stream_model& m, std::vector<double>& a) {
  double mass = 0;
  for (double v : a) mass += v;
  const double pe = mass > 0 ? a[m.ended()] / mass : 0.0;
  std::fill(a.begin(), a.end(), 0.0);
  for (std::size_t i = 0; i < m.label_count(); ++i) a[m.offset[i]] = (1 - pe) * m.initial[i];
  a[m.ended()] = m.label_count() == 0 ? 1.0 : pe;
}

void stream_initial(const stream_model& m, std::vector<double>& a) {
  std::fill(a.begin(), a.end(), 0.0);
  for (std::size_t i = 0; i < m.label_count(); ++i) a[m.offset[i]] = m.initial[i];
  if (m.label_count() == 0) a[m.ended()] = 1;
}

void normalise(std::vector<double>& v, double& log_acc) {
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

void compute_beliefs(engine& e);

// A located note of a contradiction (kept up to the capacity reserved in the constructor).
void note_contradiction(engine& e, std::int64_t t, int stream, bool malformed) {
  if (e.contradiction_log.size() < e.contradiction_log.capacity())
    e.contradiction_log.push_back({t, stream, malformed});
}

// Exact mode: the streams whose own evidence has no mass under their predictive marginal (left
// in e.marg by product_update); -1 when only their combination has none.
void note_product_contradiction(engine& e, std::int64_t t, std::span<const double> ll) {
  bool any = false;
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    double mass = e.marg[s][m.ended()];
    for (std::size_t j = 0; j + 1 < m.states; ++j)
      if (ll[static_cast<std::size_t>(m.labels[static_cast<std::size_t>(m.state_label[j])])] !=
          neg_inf)
        mass += e.marg[s][j];
    if (!(mass > 0)) {
      note_contradiction(e, t, static_cast<int>(s), false);
      any = true;
    }
  }
  if (!any) note_contradiction(e, t, -1, false);
}
void compute_marginals(engine& e);
bool engine_step_inner(engine& e, std::span<const double> ll);

// The forward of chain k restarted at this step (ignored: even the restart gave the evidence no
// mass); the fixed-lag smoothing cuts its backward there.
void mark_cut(engine& e, std::size_t k, bool ignored) {
  if (e.fls_on) e.step_cut[k] = ignored ? 2 : 1;
}

bool engine_step(engine& e, std::span<const double> ll) {
  const double log_p_before = e.log_evidence - e.log_survival;
  const bool consistent = engine_step_inner(e, ll);
  e.step_log_normaliser = (e.log_evidence - e.log_survival) - log_p_before;
  return consistent;
}

bool engine_step_inner(engine& e, std::span<const double> ll) {
  const std::size_t S = e.streams.size();
  const std::int64_t t = e.seen;
  bool consistent = true;
  // NaN or +inf is no likelihood: the sample counts as a contradiction and its evidence is
  // replaced by "no information" (0 for every label).
  for (double v : ll)
    if (std::isnan(v) || v == std::numeric_limits<double>::infinity()) {
      consistent = false;
      note_contradiction(e, t, -1, true);
      ll = e.neutral;
      break;
    }
  if (e.product) {
    if (t == 0) {
      std::copy(e.chain.initial.begin(), e.chain.initial.end(), e.alpha.begin());
      if (e.chain.has_dead_ends) std::copy(e.alpha.begin(), e.alpha.end(), e.z.begin());
    } else {
      propagate(e.chain, e.alpha, e.next);
      std::swap(e.alpha, e.next);
      if (e.chain.has_dead_ends) {
        propagate(e.chain, e.z, e.znext);
        std::swap(e.z, e.znext);
        normalise(e.z, e.log_survival);
      }
    }
    double lg = product_update(e, ll);
    if (lg == neg_inf) {
      consistent = false;
      note_product_contradiction(e, t, ll);
      product_restart(e);
      lg = product_update(e, ll);
      mark_cut(e, 0, false);
      if (lg == neg_inf) {
        // Even the restart gives the evidence no mass: keep the restarted prior, skip the sample.
        double ignored = 0;
        normalise(e.alpha, ignored);
        lg = 0;
        mark_cut(e, 0, true);
      }
    }
    e.log_evidence += lg;
  } else {
    if (t > 0 && S > 1) {
      // The other streams' beliefs at t - 1 (normalised: factorised streams keep scale 1).
      for (std::size_t s = 0; s < S; ++s)
        std::copy(e.s_alpha[s].begin(), e.s_alpha[s].end(), e.marg[s].begin());
      cross_factors(e);
      if (e.f_survival) {
        // The prior's survival: the same mean-field step from the zero-evidence beliefs z, its
        // cross factors from z (computed in the z buffers, swapped in and out without copying).
        for (std::size_t s = 0; s < S; ++s)
          std::copy(e.s_z[s].begin(), e.s_z[s].end(), e.z_marg[s].begin());
        std::swap(e.marg, e.z_marg);
        std::swap(e.s_cont, e.z_cont);
        std::swap(e.s_endw, e.z_endw);
        std::swap(e.s_newf, e.z_newf);
        cross_factors(e);
        std::swap(e.marg, e.z_marg);
        std::swap(e.s_cont, e.z_cont);
        std::swap(e.s_endw, e.z_endw);
        std::swap(e.s_newf, e.z_newf);
        for (std::size_t s = 0; s < S; ++s) {
          stream_predict(e.streams[s], e.s_psi_next[s], e.z_cont[s], e.z_endw[s], e.z_newf[s],
                         true, e.s_z[s].data(), e.s_znext[s].data(), e.s_end_mass[s].data());
          std::swap(e.s_z[s], e.s_znext[s]);
          normalise(e.s_z[s], e.log_survival);
        }
      }
    }
    for (std::size_t s = 0; s < S; ++s) {
      const stream_model& m = e.streams[s];
      auto& a = e.s_alpha[s];
      if (t > 0 && S == 1) {
        // The fused kernel: evidence and normalisation folded into the one pass.
        const bool ended_possible = a[m.ended()] > 0 || e.s_can_end[s];
        const double shift = evidence_shift(m, ll, ended_possible);
        double total = 0;
        if (shift != neg_inf) {
          auto& f = e.s_f[s];
          for (std::size_t i = 0; i < m.label_count(); ++i)
            f[i] = std::exp(ll[static_cast<std::size_t>(m.labels[i])] - shift);
          total =
              fused_step(m, e.s_psi_next[s], e.s_g[s].data(), e.s_unit_g[s].data(),
                         e.s_inv_c[s].data(), f.data(), std::exp(-shift), e.s_scale[s], a.data(),
                         e.s_next[s].data(), e.s_end_mass[s].data(), e.s_label_mass[s].data());
        }
        if (e.s_dead_ends) {
          fast_step(m, e.s_psi_next[s], e.s_g[s].data(), e.s_q[s].data(), e.s_z[s].data(),
                    e.s_znext[s].data(), e.s_end_mass[s].data());
          std::swap(e.s_z[s], e.s_znext[s]);
          normalise(e.s_z[s], e.log_survival);
        }
        if (total > 0 && std::isfinite(total)) {
          std::swap(a, e.s_next[s]);
          e.s_scale[s] = 1 / total;
          e.log_evidence += std::log(total) + shift;
          continue;
        }
        // Contradiction: rebuild the predictive belief (its `ended` mass survives the restart).
        consistent = false;
        note_contradiction(e, t, static_cast<int>(s), false);
        fast_step(m, e.s_psi_next[s], e.s_g[s].data(), e.s_q[s].data(), a.data(),
                  e.s_next[s].data(), e.s_end_mass[s].data());
        std::swap(a, e.s_next[s]);
        stream_restart(m, a);
        e.s_scale[s] = 1;
        double lg = stream_update(m, ll, a);
        mark_cut(e, s, lg == neg_inf);
        if (lg == neg_inf) {
          double ignored = 0;
          normalise(a, ignored);
          lg = 0;
        }
        e.log_evidence += lg;
        refresh_label_mass(m, a, e.s_label_mass[s].data());
        continue;
      }
      if (t == 0) {
        stream_initial(m, a);
        e.s_scale[s] = 1;
        if (e.s_dead_ends || e.f_survival) stream_initial(m, e.s_z[s]);
      } else {
        if (S == 1)
          fast_step(m, e.s_psi_next[s], e.s_g[s].data(), e.s_q[s].data(), a.data(),
                    e.s_next[s].data(), e.s_end_mass[s].data());
        else
          stream_predict(m, e.s_psi_next[s], e.s_cont[s], e.s_endw[s], e.s_newf[s], true, a.data(),
                         e.s_next[s].data(), e.s_end_mass[s].data());
        std::swap(a, e.s_next[s]);
        if (e.s_dead_ends) {
          fast_step(m, e.s_psi_next[s], e.s_g[s].data(), e.s_q[s].data(), e.s_z[s].data(),
                    e.s_znext[s].data(), e.s_end_mass[s].data());
          std::swap(e.s_z[s], e.s_znext[s]);
          normalise(e.s_z[s], e.log_survival);
        }
      }
      double lg = stream_update(m, ll, a);
      if (lg == neg_inf) {
        consistent = false;
        note_contradiction(e, t, static_cast<int>(s), false);
        stream_restart(m, a);
        lg = stream_update(m, ll, a);
        mark_cut(e, s, lg == neg_inf);
        if (lg == neg_inf) {
          double ignored = 0;
          normalise(a, ignored);
          lg = 0;
        }
      }
      e.log_evidence += lg;
      if (S == 1) refresh_label_mass(m, a, e.s_label_mass[s].data());
    }
  }
  filter_detail::advance_fixed_lag(e, t, ll, !consistent && t > 0);
  filter_detail::advance_product_viterbi(e, t, ll);
  filter_detail::record_fixed_lag_smoothing(e, t, ll);
  if (e.ckpt_every > 0 && t % e.ckpt_every == 0) {
    const std::size_t N = e.streams[0].states, k = static_cast<std::size_t>(t / e.ckpt_every);
    if ((k + 1) * N <= e.ckpt.size()) {
      const double sc = e.s_scale[0];
      const double* a = e.s_alpha[0].data();
      double* out = e.ckpt.data() + k * N;
      for (std::size_t j = 0; j < N; ++j) out[j] = a[j] * sc;
    }
  }
  if (!consistent && e.contradictions.size() < e.contradictions.capacity())
    e.contradictions.push_back(t);
  if (t < static_cast<std::int64_t>(e.history.size() / std::max<std::size_t>(ll.size(), 1)) &&
      !ll.empty()) {
    std::copy(
        ll.begin(), ll.end(),
        e.history.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(t) * ll.size()));
    e.recorded = t + 1;
  }
  e.seen = t + 1;
  if (!consistent) e.last_cut = t;
  filter_detail::record_composite_history(e);
  e.beliefs_dirty = true;
  e.marg_dirty = true;
  return consistent;
}

// Marginals per stream over local states, run-length posteriors and P(end now): computed on
// first access after a step (they cost a pass over every state; the label posteriors, P(ended)
// and the composite beliefs below do not need them in per-stream mode).
void compute_marginals(engine& e) {
  if (!e.marg_dirty) return;
  e.marg_dirty = false;
  const std::size_t S = e.streams.size();
  if (e.product) {
    product_marginals(e, e.alpha);
    // P(end now): mass flowing through events in which stream s's segment ends.
    std::fill(e.end_now.begin(), e.end_now.end(), 0.0);
    const auto& c = e.chain;
    for (std::size_t x = 0; x < c.states; ++x) {
      const double a = e.alpha[x];
      if (a == 0) continue;
      for (std::uint64_t k = c.row[x]; k < c.row[x + 1]; ++k) {
        const std::size_t y = c.col[k];
        for (std::size_t s = 0; s < S; ++s) {
          const std::size_t jx = c.local(x, s), jy = c.local(y, s);
          const stream_model& m = e.streams[s];
          if (m.state_label[jx] >= 0 && !(jy == jx + 1 && m.state_label[jy] == m.state_label[jx]))
            e.end_now[s] += a * c.prob[k];
        }
      }
    }
  } else {
    for (std::size_t s = 0; s < S; ++s) {
      const double sc = e.s_scale[s];
      for (std::size_t j = 0; j < e.s_alpha[s].size(); ++j) e.marg[s][j] = e.s_alpha[s][j] * sc;
      const stream_model& m = e.streams[s];
      const std::size_t L = m.label_count();
      // Under the stream's own chain: sum over (i, r) of alpha h c_i / W = alpha q c_i.
      double p = 0;
      for (std::size_t i = 0; i < L; ++i) {
        double c = 0;
        for (std::size_t n = 0; n <= L; ++n) c += e.s_psi_next[s][i * (L + 1) + n];
        double sum = 0;
        for (int r = 1; r <= m.max_run[i]; ++r) {
          const std::size_t j = m.offset[i] + static_cast<std::size_t>(r - 1);
          sum += e.marg[s][j] * e.s_q[s][j];
        }
        p += sum * c;
      }
      e.end_now[s] = p;
    }
  }
  for (std::size_t s = 0; s < S; ++s) {
    const stream_model& m = e.streams[s];
    std::fill(e.run_post[s].begin(), e.run_post[s].end(), 0.0);
    for (std::size_t i = 0; i < m.label_count(); ++i) {
      const double* a = e.marg[s].data() + m.offset[i];
      double* rp = e.run_post[s].data();
      for (int r = 0; r < m.max_run[i]; ++r) rp[r] += a[r];
    }
  }
}

// Label posteriors, P(ended) and composite beliefs: computed on first access after a step. In
// per-stream mode the label masses come from the step itself (one stream) or one pass over
// each stream's belief, without the marginals over run lengths.
void compute_beliefs(engine& e) {
  if (!e.beliefs_dirty) return;
  e.beliefs_dirty = false;
  const std::size_t S = e.streams.size();
  if (e.product) compute_marginals(e);
  for (std::size_t s = 0; s < S; ++s) {
    const stream_model& m = e.streams[s];
    auto& lp = e.label_post[s];
    if (e.product) {
      for (std::size_t i = 0; i < m.label_count(); ++i) {
        const double* a = e.marg[s].data() + m.offset[i];
        double sum = 0;
        for (int r = 0; r < m.max_run[i]; ++r) sum += a[r];
        lp[i] = sum;
      }
      e.ended[s] = e.marg[s][m.ended()];
      continue;
    }
    const double sc = e.s_scale[s];
    if (S == 1) {
      // The fused step keeps each label's mass up to date.
      for (std::size_t i = 0; i < m.label_count(); ++i) lp[i] = e.s_label_mass[s][i] * sc;
    } else {
      for (std::size_t i = 0; i < m.label_count(); ++i) {
        const double* a = e.s_alpha[s].data() + m.offset[i];
        double sum = 0;
        for (int r = 0; r < m.max_run[i]; ++r) sum += a[r];
        lp[i] = sum * sc;
      }
    }
    e.ended[s] = e.s_alpha[s][m.ended()] * sc;
  }
  // The filtered mass of local state j of stream s.
  const auto mass = [&e](std::size_t s, std::size_t j) {
    return e.product ? e.marg[s][j] : e.s_alpha[s][j] * e.s_scale[s];
  };
  // Composite beliefs where they are exact: single-slot composites over level-0 labels. The
  // open segment counts as ending at t + 1, so its hull is r samples long.
  const tables& t = *e.t;
  for (std::size_t h = 1; h < t.levels.size(); ++h) {
    std::fill(e.comp_active[h].begin(), e.comp_active[h].end(), 0.0);
    std::fill(e.comp_error[h].begin(), e.comp_error[h].end(), 0.0);
  }
  for (std::size_t ci = 0; ci < t.composites.size(); ++ci) {
    const auto& c = t.composites[ci];
    const auto& lv = t.levels[static_cast<std::size_t>(c.level)];
    const auto pos = static_cast<std::size_t>(
        std::find(lv.labels.begin(), lv.labels.end(), c.label) - lv.labels.begin());
    e.comp_start[ci] = -1;
    if (!e.comp_exact[ci]) {
      // Estimated below by forward filtering, backward sampling (NaN when that is off).
      e.comp_active[static_cast<std::size_t>(c.level)][pos] = std::nan("");
      continue;
    }
    double active = 0, best = 0;
    for (std::size_t s = 0; s < S; ++s) {
      const stream_model& m = e.streams[s];
      for (std::size_t i = 0; i < m.label_count(); ++i) {
        if (std::find(c.slots[0].labels.begin(), c.slots[0].labels.end(), m.labels[i]) ==
            c.slots[0].labels.end())
          continue;
        for (int r = std::max(1, c.duration_min); r <= std::min(m.max_run[i], c.duration_max);
             ++r) {
          const double p = mass(s, m.offset[i] + static_cast<std::size_t>(r - 1));
          active += p;
          if (p > best) {
            best = p;
            e.comp_start[ci] = e.seen - r;
          }
        }
      }
    }
    e.comp_active[static_cast<std::size_t>(c.level)][pos] = active;
  }
  // The exact projections first (NaN for the others), then the Monte Carlo fills the others.
  filter_detail::composite_projection(e);
  filter_detail::composite_monte_carlo(e);
}

}  // namespace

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
  if (engine_->seen > static_cast<std::int64_t>(engine_->recorded) && engine_->recorded >= 0 &&
      engine_->seen > 0)
    n.push_back(fmt::format("only the first {} samples are kept for recognition and smoothing",
                            engine_->recorded));
  if (engine_->mode == filter_mode::factorised && engine_->streams.size() > 1)
    n.push_back(engine_->f_survival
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
  return engine_->label_post.at(static_cast<std::size_t>(stream));
}
std::span<const double> filter::run_length_posterior(int stream) const {
  compute_marginals(*engine_);
  return engine_->run_post.at(static_cast<std::size_t>(stream));
}
double filter::end_now_probability(int stream) const {
  compute_marginals(*engine_);
  return engine_->end_now.at(static_cast<std::size_t>(stream));
}
double filter::stream_ended_probability(int stream) const {
  compute_beliefs(*engine_);
  return engine_->ended.at(static_cast<std::size_t>(stream));
}
std::span<const double> filter::composite_active(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp_active.at(static_cast<std::size_t>(level));
}
std::span<const double> filter::composite_projected(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp_projected.at(static_cast<std::size_t>(level));
}
std::span<const double> filter::composite_projected_error(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp_projected_error.at(static_cast<std::size_t>(level));
}
std::span<const double> filter::composite_active_error(int level) const {
  compute_beliefs(*engine_);
  return engine_->comp_error.at(static_cast<std::size_t>(level));
}
bool filter::fixed_lag_online() const {
  return (engine_->fl_on || engine_->flp_on) && engine_->recorded == engine_->seen;
}
std::span<const double> filter::fixed_lag_posterior(int stream) const {
  filter_detail::fixed_lag_smoothing(*engine_);
  const auto& v = engine_->fls_label;
  if (!engine_->fls_ready || stream < 0 || static_cast<std::size_t>(stream) >= v.size()) return {};
  return v[static_cast<std::size_t>(stream)];
}
std::int64_t filter::composite_start(int composite) const {
  compute_beliefs(*engine_);
  return engine_->comp_start.at(static_cast<std::size_t>(composite));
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
  return engine_->recorded;
}
std::span<const double> filter::recorded_evidence(std::int64_t t) const {
  const std::size_t L = engine_->t->label_count();
  return std::span<const double>(engine_->history).subspan(static_cast<std::size_t>(t) * L, L);
}

namespace filter_detail {
const engine& engine_of(const filter& f) {
  return f.detail();
}
}  // namespace filter_detail

}  // namespace maherp::runtime
