// The filter's chains: per-stream explicit-duration data and the product chain of exact mode,
// whose events are weighted by the semi-Markov weights and the Allen factor psi, then locally
// normalised (w(e) / W(x), docs/filter.md).
#include <algorithm>

#include "filter_detail.hpp"

namespace maherp::runtime::filter_detail {

stream_model make_stream_model(const tables& t, int stream) {
  stream_model m;
  m.stream = stream;
  const auto& st = t.streams[static_cast<std::size_t>(stream)];
  m.labels = st.labels;
  m.initial = st.initial;
  m.transition = st.transitions;
  std::size_t at = 0;
  for (std::size_t i = 0; i < st.labels.size(); ++i) {
    const auto& d = t.labels[static_cast<std::size_t>(st.labels[i])].duration;
    const int max = std::max(d.max, 1);
    m.max_run.push_back(max);
    m.offset.push_back(at);
    m.max_duration = std::max(m.max_duration, max);
    for (int r = 1; r <= max; ++r) {
      double h = 0;
      if (r >= d.min && static_cast<std::size_t>(r - d.min) < d.hazard.size())
        h = d.hazard[static_cast<std::size_t>(r - d.min)];
      if (r == max) h = 1;  // h(max) = 1: no segment outlives its support
      m.hazard.push_back(std::clamp(h, 0.0, 1.0));
      m.state_label.push_back(static_cast<int>(i));
      m.state_run.push_back(r);
    }
    at += static_cast<std::size_t>(max);
  }
  m.hazard.push_back(0);
  m.state_label.push_back(-1);
  m.state_run.push_back(0);
  m.states = at + 1;
  return m;
}

std::size_t product_size(const std::vector<const stream_model*>& streams) {
  std::size_t n = 1;
  for (const auto* s : streams) {
    if (s->states != 0 && n > std::numeric_limits<std::size_t>::max() / s->states)
      return std::numeric_limits<std::size_t>::max();
    n *= s->states;
  }
  return n;
}

namespace {

// One stream's choice in an event: continue (next = -2), end with a new label (next >= 0), end
// the stream (next = -1), or stay ended (next = -3).
struct option {
  int next;
  double weight;
  std::size_t successor;  // local state
};

struct builder {
  const tables& t;
  const product_chain& c;
  std::vector<std::vector<option>> options;  // per stream, for the state being expanded
  std::vector<int> label, run;               // per stream: table label (-1 ended), run length
  std::vector<int> chosen;                   // per stream: index into options
  std::vector<std::pair<std::uint32_t, double>> out;

  // psi over the pairs decided by the event `chosen` (docs/filter.md, "Which pairs psi scores").
  double psi() const {
    const std::size_t S = c.streams.size();
    double w = 1;
    for (std::size_t s = 0; s < S && w > 0; ++s) {
      const option& os = options[s][static_cast<std::size_t>(chosen[s])];
      if (label[s] < 0 || os.next == -2) continue;  // only an ending segment decides pairs
      for (std::size_t u = 0; u < S && w > 0; ++u) {
        const option& ou = options[u][static_cast<std::size_t>(chosen[u])];
        // Meets: the segment ending now and a segment starting now (this stream or another).
        if (ou.next >= 0)
          w *= filter_detail::psi(t, label[s],
                                  c.streams[u]->labels[static_cast<std::size_t>(ou.next)],
                                  allen::basic::meets);
        if (u == s || label[u] < 0) continue;
        if (ou.next == -2) {
          // s ends, u goes on: compare starts (a larger run started earlier).
          const allen::basic k = run[s] > run[u]    ? allen::basic::overlaps
                                 : run[s] == run[u] ? allen::basic::starts
                                                    : allen::basic::during;
          w *= filter_detail::psi(t, label[s], label[u], k);
        } else if (u > s) {
          // Both end now (each unordered pair once): finished_by / equals / finishes.
          const allen::basic k = run[s] > run[u]    ? allen::basic::finished_by
                                 : run[s] == run[u] ? allen::basic::equals
                                                    : allen::basic::finishes;
          w *= filter_detail::psi(t, label[s], label[u], k);
        }
      }
    }
    return w;
  }

  void expand(std::size_t s, double w, std::size_t y) {
    if (w <= 0) return;
    if (s == c.streams.size()) {
      const double p = w * psi();
      if (p > 0) out.emplace_back(static_cast<std::uint32_t>(y), p);
      return;
    }
    for (std::size_t k = 0; k < options[s].size(); ++k) {
      chosen[s] = static_cast<int>(k);
      const option& o = options[s][k];
      expand(s + 1, w * o.weight, y + o.successor * c.stride[s]);
    }
  }
};

}  // namespace

bool build_product_chain(const tables& t, const std::vector<const stream_model*>& streams,
                         std::size_t max_entries, product_chain& c) {
  c.streams = streams;
  const std::size_t S = streams.size();
  c.stride.assign(S, 1);
  for (std::size_t s = 1; s < S; ++s) c.stride[s] = c.stride[s - 1] * streams[s - 1]->states;
  c.states = product_size(streams);
  if (c.states > std::numeric_limits<std::uint32_t>::max()) return false;
  builder b{t,
            c,
            std::vector<std::vector<option>>(S),
            std::vector<int>(S),
            std::vector<int>(S),
            std::vector<int>(S),
            {}};
  c.row.assign(c.states + 1, 0);
  c.col.clear();
  c.prob.clear();
  c.has_dead_ends = false;
  for (std::size_t x = 0; x < c.states; ++x) {
    for (std::size_t s = 0; s < S; ++s) {
      const stream_model& m = *streams[s];
      const std::size_t j = c.local(x, s);
      auto& opts = b.options[s];
      opts.clear();
      const int i = m.state_label[j];
      if (i < 0) {
        b.label[s] = -1;
        b.run[s] = 0;
        opts.push_back({-3, 1.0, j});
        continue;
      }
      b.label[s] = m.labels[static_cast<std::size_t>(i)];
      b.run[s] = m.state_run[j];
      const double h = m.hazard[j];
      if (h < 1) opts.push_back({-2, 1 - h, j + 1});
      if (h > 0) {
        const std::size_t L = m.labels.size();
        for (std::size_t n = 0; n <= L; ++n) {
          const double p = m.transition[static_cast<std::size_t>(i) * (L + 1) + n];
          if (!(p > 0)) continue;
          if (n == L)
            opts.push_back({-1, h * p, m.ended()});
          else
            opts.push_back({static_cast<int>(n), h * p, m.offset[n]});
        }
      }
    }
    b.out.clear();
    b.expand(0, 1.0, 0);
    double W = 0;
    for (const auto& e : b.out) W += e.second;
    if (!(W > 0)) {
      c.has_dead_ends = true;
    } else {
      if (c.col.size() + b.out.size() > max_entries) return false;
      for (const auto& e : b.out) {
        c.col.push_back(e.first);
        c.prob.push_back(e.second / W);
      }
    }
    c.row[x + 1] = c.col.size();
  }
  // t = 0: every stream draws its first label with r = 1; no pair is decided yet.
  c.initial.assign(c.states, 0.0);
  std::vector<std::size_t> pick(S, 0);
  while (true) {
    double w = 1;
    std::size_t x = 0;
    for (std::size_t s = 0; s < S; ++s) {
      const stream_model& m = *streams[s];
      if (m.labels.empty()) {
        x += m.ended() * c.stride[s];
        continue;
      }
      w *= m.initial[pick[s]];
      x += m.offset[pick[s]] * c.stride[s];
    }
    if (w > 0) c.initial[x] += w;
    std::size_t s = 0;
    for (; s < S; ++s) {
      const std::size_t L = std::max<std::size_t>(streams[s]->labels.size(), 1);
      if (++pick[s] < L) break;
      pick[s] = 0;
    }
    if (s == S) break;
  }
  return true;
}

}  // namespace maherp::runtime::filter_detail
