// The runtime tables' own arithmetic: relation masks, survival and hazard, lookups, the file hash.
#include "maherp/runtime/tables.hpp"

#include "maherp/runtime/hash.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace maherp::runtime {

namespace {

double log_or_minus_infinity(double x) {
  return x > 0 ? std::log(x) : -std::numeric_limits<double>::infinity();
}

}  // namespace

void derive_duration_logs(duration_table& d) {
  auto logs = [](const std::vector<double>& in, std::vector<double>& out) {
    out.resize(in.size());
    std::transform(in.begin(), in.end(), out.begin(), log_or_minus_infinity);
  };
  logs(d.pmf, d.log_pmf);
  logs(d.survival, d.log_survival);
  logs(d.hazard, d.log_hazard);
}

void derive_duration(duration_table& d) {
  const std::size_t n = d.pmf.size();
  d.survival.assign(n, 0.0);
  d.hazard.assign(n, 1.0);
  // S(d) = p(d) + S(d + 1), summed from the tail so that small tail masses are not lost; the
  // rounding of a sum of ~1 may pass 1 by an ulp or two, which the clamp removes.
  double tail = 0;
  for (std::size_t k = n; k-- > 0;) {
    tail += d.pmf[k];
    d.survival[k] = std::min(1.0, tail);
  }
  // h(d) = p(d) / S(d); a point the segment cannot reach (S = 0) ends it for certain, and so does
  // the last point of the support, where S(max) = p(max).
  for (std::size_t k = 0; k + 1 < n; ++k)
    d.hazard[k] = d.survival[k] > 0 ? std::min(1.0, d.pmf[k] / d.survival[k]) : 1.0;
  if (n > 0) d.hazard[n - 1] = 1.0;
  derive_duration_logs(d);
}

std::optional<pair_rule> tables::soft_rule(int a, int b) const {
  const bool swap = a > b;
  const int lo = swap ? b : a, hi = swap ? a : b;
  auto it = std::lower_bound(admissible.soft.begin(), admissible.soft.end(), std::pair{lo, hi},
                             [](const pair_rule& r, std::pair<int, int> key) {
                               return std::pair{r.a, r.b} < key;
                             });
  if (it == admissible.soft.end() || it->a != lo || it->b != hi) return std::nullopt;
  pair_rule r = *it;
  if (swap) {
    std::swap(r.a, r.b);
    r.relations = converse_mask(r.relations);
  }
  return r;
}

double tables::plausibility(int a, int b, int k) const {
  const relation_mask bit = static_cast<relation_mask>(1u << k);
  if (!(admissible_mask(static_cast<std::size_t>(a), static_cast<std::size_t>(b)) & bit))
    return 0.0;
  if (auto r = soft_rule(a, b)) return (r->relations & bit) ? r->confidence : 1.0 - r->confidence;
  return 1.0;
}

std::optional<int> tables::find_label(std::string_view name) const {
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

std::string fnv1a64_hex(std::string_view bytes) {
  std::uint64_t h = fnv1a64(bytes);
  static constexpr char digits[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, h >>= 4) out[static_cast<std::size_t>(i)] = digits[h & 0xF];
  return out;
}

}  // namespace maherp::runtime
