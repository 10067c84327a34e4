// Synthetic evidence drawn from a sampled truth under the noise model of docs/filter.md.
#include <algorithm>
#include <cmath>

#include "maherp/runtime/evidence.hpp"

namespace maherp::runtime {

double standard_normal(random_source& rng) {
  // 1 - u lies in (0, 1]: the logarithm is finite.
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

evidence_table synthetic_evidence(const tables& t, const sample_result& truth, std::int64_t samples,
                                  const evidence_noise& noise, std::uint64_t seed) {
  evidence_table e;
  e.label_count = t.labels.size();
  e.values.assign(static_cast<std::size_t>(std::max<std::int64_t>(samples, 0)) * e.label_count,
                  0.0);
  // The truth's level-0 segments per stream, in time order.
  std::vector<std::vector<const sampled_interval*>> by_stream(t.streams.size());
  for (const auto& x : truth.intervals)
    if (x.level == 0 && x.stream >= 0 && static_cast<std::size_t>(x.stream) < by_stream.size())
      by_stream[static_cast<std::size_t>(x.stream)].push_back(&x);
  for (auto& v : by_stream)
    std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->start < b->start; });
  // Its own generator: the noise does not change the timeline drawn with the same seed.
  std::uint64_t st = seed ^ 0x65766964656e6365ull;  // "evidence"
  random_source rng(splitmix64(st));
  std::vector<std::size_t> cursor(t.streams.size(), 0);
  std::vector<double> score;
  for (std::int64_t time = 0; time < samples; ++time) {
    auto row = e.row(time);
    for (std::size_t s = 0; s < t.streams.size(); ++s) {
      const auto& labels = t.streams[s].labels;
      auto& segs = by_stream[s];
      while (cursor[s] < segs.size() && segs[cursor[s]]->end <= time) ++cursor[s];
      int truth_label = -1;  // -1: the stream has ended (or not started)
      if (cursor[s] < segs.size() && segs[cursor[s]]->start <= time)
        truth_label = segs[cursor[s]]->label;
      score.assign(labels.size() + 1, 0.0);
      for (std::size_t j = 0; j <= labels.size(); ++j) {
        const bool is_true = j < labels.size() ? labels[j] == truth_label : truth_label < 0;
        score[j] = (is_true ? 0.0 : -noise.margin) + noise.sd * standard_normal(rng);
      }
      for (std::size_t j = 0; j < labels.size(); ++j)
        row[static_cast<std::size_t>(labels[j])] = score[j] - score[labels.size()];
    }
  }
  return e;
}

}  // namespace maherp::runtime
