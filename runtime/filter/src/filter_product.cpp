// Exact mode over several streams: the forward on the product chain of every stream's (label, run
// length) states, its restart after a contradiction and the beliefs read from it (docs/filter.md).
#include <algorithm>
#include <cmath>
#include <limits>

#include "filter_detail.hpp"

namespace maherp::runtime::filter_detail {

namespace {

// alpha (normalised) times the chain's transition matrix into out; returns nothing: dead-end
// mass simply disappears.
void propagate(const product_chain& c, const std::vector<double>& in, std::vector<double>& out) {
  std::fill(out.begin(), out.end(), 0.0);
  for (std::size_t x = 0; x < c.states; ++x) {
    const double a = in[x];
    if (a == 0) continue;
    for (std::uint64_t k = c.row[x]; k < c.row[x + 1]; ++k) out[c.col[k]] += a * c.prob[k];
  }
}

void product_marginals(engine& e, const std::vector<double>& v) {
  const auto& c = e.exact.chain;
  for (auto& m : e.post.marg) std::fill(m.begin(), m.end(), 0.0);
  const std::size_t S = c.streams.size();
  for (std::size_t x = 0; x < c.states; ++x) {
    const double a = v[x];
    if (a == 0) continue;
    std::size_t rest = x;
    for (std::size_t s = 0; s < S; ++s) {
      const std::size_t n = c.streams[s]->states;
      e.post.marg[s][rest % n] += a;
      rest /= n;
    }
  }
}

// Applies the evidence to alpha (a predictive distribution); returns the normaliser's log, or -inf
// when every state has zero mass.
double product_update(engine& e, std::span<const double> ll) {
  const auto& c = e.exact.chain;
  const std::size_t S = c.streams.size();
  product_marginals(e, e.exact.alpha);
  double shift_sum = 0;
  for (std::size_t s = 0; s < S; ++s) {
    const stream_model& m = *c.streams[s];
    const bool ended_possible = e.post.marg[s][m.ended()] > 0;
    const double shift = evidence_shift(m, ll, ended_possible);
    if (shift == neg_inf) return neg_inf;
    shift_sum += shift;
    auto& f = e.exact.local_evidence[s];
    for (std::size_t j = 0; j < m.states; ++j) {
      const int i = m.state_label[j];
      const double lam =
          i < 0 ? 0.0 : ll[static_cast<std::size_t>(m.labels[static_cast<std::size_t>(i)])];
      f[j] = std::exp(lam - shift);
    }
  }
  double total = 0;
  for (std::size_t x = 0; x < c.states; ++x) {
    double a = e.exact.alpha[x];
    if (a != 0) {
      std::size_t rest = x;
      for (std::size_t s = 0; s < S; ++s) {
        const std::size_t n = c.streams[s]->states;
        a *= e.exact.local_evidence[s][rest % n];
        rest /= n;
      }
    }
    e.exact.next[x] = a;
    total += a;
  }
  // A contradiction leaves the predictive belief in alpha for the restart.
  if (!(total > 0) || !std::isfinite(total)) return neg_inf;
  std::swap(e.exact.alpha, e.exact.next);
  const double inv = 1 / total;
  for (double& a : e.exact.alpha) a *= inv;
  return std::log(total) + shift_sum;
}

// The restart after a contradiction: streams that had ended (with the predictive probability
// of having ended) stay ended, every other stream starts afresh from its initial distribution.
void product_restart(engine& e) {
  const auto& c = e.exact.chain;
  const std::size_t S = c.streams.size();
  product_marginals(e, e.exact.alpha);
  std::vector<double>& p = e.exact.next;  // scratch of the right size
  for (std::size_t x = 0; x < c.states; ++x) {
    double w = 1;
    std::size_t rest = x;
    for (std::size_t s = 0; s < S && w > 0; ++s) {
      const stream_model& m = *c.streams[s];
      const std::size_t j = rest % m.states;
      rest /= m.states;
      double mass = 0;
      for (double a : e.post.marg[s]) mass += a;
      const double pe = mass > 0 ? e.post.marg[s][m.ended()] / mass : 0.0;
      if (j == m.ended())
        w *= pe;
      else if (m.state_run[j] == 1)
        w *= (1 - pe) * m.initial[static_cast<std::size_t>(m.state_label[j])];
      else
        w = 0;
    }
    p[x] = w;
  }
  std::swap(e.exact.alpha, e.exact.next);
}

// Exact mode: the streams whose own evidence has no mass under their predictive marginal (left
// in e.post.marg by product_update); -1 when only their combination has none.
void note_product_contradiction(engine& e, std::int64_t t, std::span<const double> ll) {
  bool any = false;
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    double mass = e.post.marg[s][m.ended()];
    for (std::size_t j = 0; j + 1 < m.states; ++j)
      if (ll[static_cast<std::size_t>(m.labels[static_cast<std::size_t>(m.state_label[j])])] !=
          neg_inf)
        mass += e.post.marg[s][j];
    if (!(mass > 0)) {
      e.note_contradiction(t, static_cast<int>(s), false);
      any = true;
    }
  }
  if (!any) e.note_contradiction(t, -1, false);
}

}  // namespace

void product_mode::setup(engine& e) {
  const std::size_t N = chain.states;
  alpha.assign(N, 0.0);
  next.assign(N, 0.0);
  if (chain.has_dead_ends) {
    z.assign(N, 0.0);
    znext.assign(N, 0.0);
  }
  local_evidence.resize(e.streams.size());
  for (std::size_t s = 0; s < e.streams.size(); ++s)
    local_evidence[s].assign(e.streams[s].states, 0.0);
}

bool product_mode::step(engine& e, std::int64_t t, std::span<const double> ll) {
  bool consistent = true;
  if (t == 0) {
    std::copy(chain.initial.begin(), chain.initial.end(), alpha.begin());
    if (chain.has_dead_ends) std::copy(alpha.begin(), alpha.end(), z.begin());
  } else {
    propagate(chain, alpha, next);
    std::swap(alpha, next);
    if (chain.has_dead_ends) {
      propagate(chain, z, znext);
      std::swap(z, znext);
      normalise(z, e.log_survival);
    }
  }
  double lg = product_update(e, ll);
  if (lg == neg_inf) {
    consistent = false;
    note_product_contradiction(e, t, ll);
    product_restart(e);
    lg = product_update(e, ll);
    e.lag_smooth.mark_cut(0, false);
    if (lg == neg_inf) {
      // Even the restart gives the evidence no mass: keep the restarted prior, skip the sample.
      double ignored = 0;
      normalise(alpha, ignored);
      lg = 0;
      e.lag_smooth.mark_cut(0, true);
    }
  }
  e.log_evidence += lg;
  return consistent;
}

void product_mode::marginals(engine& e) {
  const std::size_t S = e.streams.size();
  product_marginals(e, alpha);
  // P(end now): mass flowing through events in which stream s's segment ends.
  std::fill(e.post.end_now.begin(), e.post.end_now.end(), 0.0);
  const auto& c = chain;
  for (std::size_t x = 0; x < c.states; ++x) {
    const double a = alpha[x];
    if (a == 0) continue;
    for (std::uint64_t k = c.row[x]; k < c.row[x + 1]; ++k) {
      const std::size_t y = c.col[k];
      for (std::size_t s = 0; s < S; ++s) {
        const std::size_t jx = c.local(x, s), jy = c.local(y, s);
        const stream_model& m = e.streams[s];
        if (m.state_label[jx] >= 0 && !(jy == jx + 1 && m.state_label[jy] == m.state_label[jx]))
          e.post.end_now[s] += a * c.prob[k];
      }
    }
  }
}

void product_mode::label_posteriors(engine& e) {
  compute_marginals(e);
  for (std::size_t s = 0; s < e.streams.size(); ++s) {
    const stream_model& m = e.streams[s];
    auto& lp = e.post.label[s];
    for (std::size_t i = 0; i < m.label_count(); ++i) {
      const double* a = e.post.marg[s].data() + m.offset[i];
      double sum = 0;
      for (int r = 0; r < m.max_run[i]; ++r) sum += a[r];
      lp[i] = sum;
    }
    e.post.ended[s] = e.post.marg[s][m.ended()];
  }
}

belief_view product_mode::belief(const engine&, std::size_t) const {
  return {alpha.data(), 1.0};
}

double product_mode::mass(const engine& e, std::size_t s, std::size_t j) const {
  return e.post.marg[s][j];
}

}  // namespace maherp::runtime::filter_detail
