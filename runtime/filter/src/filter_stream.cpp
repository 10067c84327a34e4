// The modes on each stream's own (label, run length) chain: one stream (its exact forward, fused
// with the evidence) and several streams factorised with mean-field cross-stream psi; their
// restart after a contradiction and the beliefs read from them (docs/filter.md).
#include <algorithm>
#include <cmath>

#include "filter_detail.hpp"
#include "kernels.hpp"

namespace maherp::runtime::filter_detail {

using kernels::continue_sum;

namespace {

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

// After a contradiction at t with the predictive belief in a: stream s restarts from `initial`
// (its `ended` mass survives) and takes the evidence again; returns the log normaliser, 0 where
// even the restart gives the evidence no mass (the sample is then ignored).
double restart_stream(engine& e, std::size_t s, std::span<const double> ll,
                      std::vector<double>& a) {
  const stream_model& m = e.streams[s];
  stream_restart(m, a);
  double lg = stream_update(m, ll, a);
  e.lag_smooth.mark_cut(s, lg == neg_inf);
  if (lg == neg_inf) {
    double ignored = 0;
    normalise(a, ignored);
    lg = 0;
  }
  return lg;
}

// The evidence at t on stream s's predictive belief a, and after a contradiction (consistent
// set false) the restart; returns the log normaliser.
double update_stream(engine& e, std::size_t s, std::int64_t t, std::span<const double> ll,
                     std::vector<double>& a, bool& consistent) {
  double lg = stream_update(e.streams[s], ll, a);
  if (lg == neg_inf) {
    consistent = false;
    e.note_contradiction(t, static_cast<int>(s), false);
    lg = restart_stream(e, s, ll, a);
  }
  return lg;
}

}  // namespace

// --- reads shared by the per-stream modes ---------------------------------------------------

void stream_mode::marginals(engine& e) {
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const double sc = e.per_stream[s].scale;
    for (std::size_t j = 0; j < e.per_stream[s].alpha.size(); ++j)
      e.post.marg[s][j] = e.per_stream[s].alpha[j] * sc;
    const stream_model& m = e.streams[s];
    const std::size_t L = m.label_count();
    // Under the stream's own chain: sum over (i, r) of alpha h c_i / W = alpha q c_i.
    double p = 0;
    for (std::size_t i = 0; i < L; ++i) {
      double c = 0;
      for (std::size_t n = 0; n <= L; ++n) c += e.kernels[s].psi_next[i * (L + 1) + n];
      double sum = 0;
      for (int r = 1; r <= m.max_run[i]; ++r) {
        const std::size_t j = m.offset[i] + static_cast<std::size_t>(r - 1);
        sum += e.post.marg[s][j] * e.kernels[s].q[j];
      }
      p += sum * c;
    }
    e.post.end_now[s] = p;
  }
}

void stream_mode::label_posteriors(engine& e) {
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    auto& lp = e.post.label[s];
    const double sc = e.per_stream[s].scale;
    for (std::size_t i = 0; i < m.label_count(); ++i) {
      const double* a = e.per_stream[s].alpha.data() + m.offset[i];
      double sum = 0;
      for (int r = 0; r < m.max_run[i]; ++r) sum += a[r];
      lp[i] = sum * sc;
    }
    e.post.ended[s] = e.per_stream[s].alpha[m.ended()] * sc;
  }
}

belief_view stream_mode::belief(const engine& e, std::size_t k) const {
  return {e.per_stream[k].alpha.data(), e.per_stream[k].scale};
}

double stream_mode::mass(const engine& e, std::size_t s, std::size_t j) const {
  return e.per_stream[s].alpha[j] * e.per_stream[s].scale;
}

// --- one stream -----------------------------------------------------------------------------

bool single_stream_mode::step(engine& e, std::int64_t t, std::span<const double> ll) {
  bool consistent = true;
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    const stream_kernel& k = e.kernels[s];
    stream_forward& sf = e.per_stream[s];
    auto& a = sf.alpha;
    if (t == 0) {
      stream_initial(m, a);
      sf.scale = 1;
      if (dead_ends) stream_initial(m, sf.z);
      e.log_evidence += update_stream(e, s, t, ll, a, consistent);
      refresh_label_mass(m, a, sf.label_mass.data());
      continue;
    }
    // The fused kernel: evidence and normalisation folded into the one pass.
    const bool ended_possible = a[m.ended()] > 0 || k.can_end;
    const double shift = evidence_shift(m, ll, ended_possible);
    double total = 0;
    if (shift != neg_inf) {
      auto& f = sf.f;
      for (std::size_t i = 0; i < m.label_count(); ++i)
        f[i] = std::exp(ll[static_cast<std::size_t>(m.labels[i])] - shift);
      total = fused_step(m, k.psi_next, k.g.data(), k.unit_g.data(), k.inv_c.data(), f.data(),
                         std::exp(-shift), sf.scale, a.data(), sf.next.data(), sf.end_mass.data(),
                         sf.label_mass.data());
    }
    if (dead_ends) {
      fast_step(m, k.psi_next, k.g.data(), k.q.data(), sf.z.data(), sf.znext.data(),
                sf.end_mass.data());
      std::swap(sf.z, sf.znext);
      normalise(sf.z, e.log_survival);
    }
    if (total > 0 && std::isfinite(total)) {
      std::swap(a, sf.next);
      sf.scale = 1 / total;
      e.log_evidence += std::log(total) + shift;
      continue;
    }
    // Contradiction: rebuild the predictive belief (its `ended` mass survives the restart).
    consistent = false;
    e.note_contradiction(t, static_cast<int>(s), false);
    fast_step(m, k.psi_next, k.g.data(), k.q.data(), a.data(), sf.next.data(), sf.end_mass.data());
    std::swap(a, sf.next);
    sf.scale = 1;
    e.log_evidence += restart_stream(e, s, ll, a);
    refresh_label_mass(m, a, sf.label_mass.data());
  }
  return consistent;
}

void single_stream_mode::label_posteriors(engine& e) {
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    auto& lp = e.post.label[s];
    const double sc = e.per_stream[s].scale;
    // The fused step keeps each label's mass up to date.
    for (std::size_t i = 0; i < m.label_count(); ++i) lp[i] = e.per_stream[s].label_mass[i] * sc;
    e.post.ended[s] = e.per_stream[s].alpha[m.ended()] * sc;
  }
}

// --- several streams, factorised ------------------------------------------------------------

void cross_factors::setup(const std::vector<stream_model>& streams) {
  cont.resize(streams.size());
  endw.resize(streams.size());
  newf.resize(streams.size());
  for (std::size_t s = 0; s < streams.size(); ++s) {
    cont[s].assign(streams[s].states, 0.0);
    endw[s].assign(streams[s].states, 0.0);
    newf[s].assign(streams[s].label_count(), 1.0);
  }
}

// Mean-field cross-stream factors of every stream from the other streams' beliefs at t - 1
// (docs/filter.md, "Factorised mode"): Xc, Xe per local state, Y per label of new segments.
void factorised_mode::compute_cross_factors(const engine& e,
                                            const std::vector<std::vector<double>>& marg,
                                            cross_factors& out) {
  const std::size_t S = e.streams.size();
  // Prefix sums of continuing (beta (1 - h)) and ending (beta h) mass per label and run length.
  for (std::size_t u = 0; u < S; ++u) {
    const stream_model& m = e.streams[u];
    const std::size_t W = static_cast<std::size_t>(m.max_duration) + 2;
    auto& pc = prefix_c[u];
    auto& pe = prefix_e[u];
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
          const double b = marg[u][j];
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
    auto& xc = out.cont[s];
    auto& xe = out.endw[s];
    auto& y = out.newf[s];
    std::fill(xc.begin(), xc.end(), 1.0);
    std::fill(xe.begin(), xe.end(), 1.0);
    std::fill(y.begin(), y.end(), 1.0);
    for (std::size_t u = 0; u < S; ++u) {
      if (u == s) continue;
      const stream_model& o = e.streams[u];
      const std::size_t W = static_cast<std::size_t>(o.max_duration) + 2;
      const auto& pc = prefix_c[u];
      const auto& pe = prefix_e[u];
      const std::size_t Lo = o.label_count();
      const auto& pv = pairs[s * S + u];
      for (std::size_t n = 0; n < m.label_count(); ++n) {
        double loss = 0;
        for (std::size_t l = 0; l < Lo; ++l)
          loss += pe[l * W + W - 1] * (1 - pv[n * Lo + l].meets_new);
        y[n] *= std::max(0.0, 1 - loss);
      }
      for (std::size_t a = 0; a < m.label_count(); ++a) {
        for (std::size_t l = 0; l < Lo; ++l) {
          const cross_pair& cp = pv[a * Lo + l];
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

bool factorised_mode::step(engine& e, std::int64_t t, std::span<const double> ll) {
  const std::size_t S = e.streams.size();
  bool consistent = true;
  if (t > 0) {
    // The other streams' beliefs at t - 1 (normalised: factorised streams keep scale 1).
    for (std::size_t s = 0; s < S; ++s)
      std::copy(e.per_stream[s].alpha.begin(), e.per_stream[s].alpha.end(), e.post.marg[s].begin());
    compute_cross_factors(e, e.post.marg, factors);
    if (survival.on) {
      // The prior's survival: the same mean-field step from the zero-evidence beliefs z, its
      // cross factors from z.
      for (std::size_t s = 0; s < S; ++s)
        std::copy(e.per_stream[s].z.begin(), e.per_stream[s].z.end(), survival.marg[s].begin());
      compute_cross_factors(e, survival.marg, survival.factors);
      for (std::size_t s = 0; s < S; ++s) {
        stream_forward& sf = e.per_stream[s];
        stream_predict(e.streams[s], e.kernels[s].psi_next, survival.factors.cont[s],
                       survival.factors.endw[s], survival.factors.newf[s], true, sf.z.data(),
                       sf.znext.data(), sf.end_mass.data());
        std::swap(sf.z, sf.znext);
        normalise(sf.z, e.log_survival);
      }
    }
  }
  for (std::size_t s = 0; s < S; ++s) {
    const stream_model& m = e.streams[s];
    stream_forward& sf = e.per_stream[s];
    auto& a = sf.alpha;
    if (t == 0) {
      stream_initial(m, a);
      sf.scale = 1;
      if (survival.on) stream_initial(m, sf.z);
    } else {
      stream_predict(m, e.kernels[s].psi_next, factors.cont[s], factors.endw[s], factors.newf[s],
                     true, a.data(), sf.next.data(), sf.end_mass.data());
      std::swap(a, sf.next);
    }
    e.log_evidence += update_stream(e, s, t, ll, a, consistent);
  }
  return consistent;
}

void factorised_mode::setup(engine& e) {
  const tables& t = *e.t;
  const std::size_t S = e.streams.size();
  factors.setup(e.streams);
  prefix_c.resize(S);
  prefix_e.resize(S);
  for (std::size_t s = 0; s < S; ++s) {
    const std::size_t W = static_cast<std::size_t>(e.streams[s].max_duration) + 2;
    prefix_c[s].assign(e.streams[s].label_count() * W, 0.0);
    prefix_e[s].assign(e.streams[s].label_count() * W, 0.0);
  }
  // The survival Z_t comes from a second mean-field recursion with zero evidence, run where a
  // dead end is possible (a same-stream or cross-stream psi of 0).
  survival.on = false;
  for (const auto& k : e.kernels) survival.on = survival.on || k.dead_end;
  pairs.assign(S * S, {});
  for (std::size_t s = 0; s < S && S > 1; ++s)
    for (std::size_t u = 0; u < S; ++u) {
      if (u == s) continue;
      const stream_model& m = e.streams[s];
      const stream_model& other = e.streams[u];
      const std::size_t Lo = other.label_count();
      auto& v = pairs[s * S + u];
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
                       cp.e_starts == 1 && cp.e_during == 1 && cp.e_fby == 1 && cp.e_equals == 1 &&
                       cp.e_fin == 1 && std::abs(mm - 1) < 1e-15;
          if (!cp.trivial &&
              (cp.c_over == 0 || cp.c_starts == 0 || cp.c_during == 0 || cp.e_over == 0 ||
               cp.e_starts == 0 || cp.e_during == 0 || cp.e_fby == 0 || cp.e_equals == 0 ||
               cp.e_fin == 0 || cp.meets_new == 0))
            survival.on = true;
          v.push_back(cp);
        }
    }
  if (!survival.on) return;
  survival.marg.resize(S);
  for (std::size_t s = 0; s < S; ++s) {
    survival.marg[s].assign(e.streams[s].states, 0.0);
    e.per_stream[s].z.assign(e.streams[s].states, 0.0);
    e.per_stream[s].znext.assign(e.streams[s].states, 0.0);
  }
  survival.factors.setup(e.streams);
}

}  // namespace maherp::runtime::filter_detail
