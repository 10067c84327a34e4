// The filter's numeric kernels: two-double SIMD sums in a fixed order, the dot products and
// scaled stores of the forward, backward and projection passes, and the evidence factors.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace maherp::runtime::filter_detail::kernels {

// The largest exponent of an evidence factor of `ended` (score 0, shifted by the largest label
// score): exp(700) is finite, exp(710) is not.
inline constexpr double max_factor_exponent = 700.0;

// exp(0 - shift), the evidence factor of `ended` at a sample, capped so that it cannot overflow.
inline double ended_factor(double shift) {
  return std::exp(std::min(-shift, max_factor_exponent));
}

// The shift of a recorded sample's factors over a stream: its largest label score (0 when every
// label has -inf).
inline double record_shift(std::span<const int> labels, const double* row) {
  double shift = -std::numeric_limits<double>::infinity();
  for (int l : labels) shift = std::max(shift, row[static_cast<std::size_t>(l)]);
  return shift == -std::numeric_limits<double>::infinity() ? 0.0 : shift;
}

// Two doubles per operation with four independent accumulators (SSE2, the x86-64 baseline;
// GCC and Clang vector extension): the compiler does not reorder floating-point sums itself.
using v2d = double __attribute__((vector_size(16)));
inline v2d load2(const double* p) {
  v2d v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store2(double* p, v2d v) {
  std::memcpy(p, &v, sizeof v);
}
inline double hsum(v2d a, v2d b, v2d c, v2d d) {
  const v2d s = (a + b) + (c + d);
  return s[0] + s[1];
}

// Stores four two-double results at out[0 .. 8) and adds each to its own sum.
inline void store_add(double* out, v2d x0, v2d x1, v2d x2, v2d x3, v2d& s0, v2d& s1, v2d& s2,
                      v2d& s3) {
  store2(out, x0);
  store2(out + 2, x1);
  store2(out + 4, x2);
  store2(out + 6, x3);
  s0 += x0;
  s1 += x1;
  s2 += x2;
  s3 += x3;
}

// out[k] = a[k] g[k] c for k < n; returns the sum of out. With unit (g = 1 throughout) g is not
// read: a x 1 is a.
template <bool unit = false>
inline double scale_store_sum(const double* __restrict a, const double* __restrict g, double c,
                              double* __restrict out, std::size_t n) {
  const v2d cv = {c, c};
  v2d s0 = {0, 0}, s1 = s0, s2 = s0, s3 = s0;
  const auto ag = [a, g](std::size_t k) {
    return unit ? load2(a + k) : load2(a + k) * load2(g + k);
  };
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const v2d x0 = ag(k) * cv, x1 = ag(k + 2) * cv;
    const v2d x2 = ag(k + 4) * cv, x3 = ag(k + 6) * cv;
    store_add(out + k, x0, x1, x2, x3, s0, s1, s2, s3);
  }
  double s = hsum(s0, s1, s2, s3);
  for (; k < n; ++k) s += (out[k] = (unit ? a[k] : a[k] * g[k]) * c);
  return s;
}

// sum_k a[k] b[k] for k < n.
inline double dot(const double* __restrict a, const double* __restrict b, std::size_t n) {
  v2d s0 = {0, 0}, s1 = s0, s2 = s0, s3 = s0;
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    s0 += load2(a + k) * load2(b + k);
    s1 += load2(a + k + 2) * load2(b + k + 2);
    s2 += load2(a + k + 4) * load2(b + k + 4);
    s3 += load2(a + k + 6) * load2(b + k + 6);
  }
  double s = hsum(s0, s1, s2, s3);
  for (; k < n; ++k) s += a[k] * b[k];
  return s;
}

// out[k] = g[k] c b[k] + q[k] B for k < n; returns the sum of out.
inline double back_store_sum(const double* __restrict g, const double* __restrict b,
                             const double* __restrict q, double c, double B, double* __restrict out,
                             std::size_t n) {
  const v2d cv = {c, c}, Bv = {B, B};
  v2d s0 = {0, 0}, s1 = s0, s2 = s0, s3 = s0;
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const v2d x0 = load2(g + k) * cv * load2(b + k) + load2(q + k) * Bv;
    const v2d x1 = load2(g + k + 2) * cv * load2(b + k + 2) + load2(q + k + 2) * Bv;
    const v2d x2 = load2(g + k + 4) * cv * load2(b + k + 4) + load2(q + k + 4) * Bv;
    const v2d x3 = load2(g + k + 6) * cv * load2(b + k + 6) + load2(q + k + 6) * Bv;
    store_add(out + k, x0, x1, x2, x3, s0, s1, s2, s3);
  }
  double s = hsum(s0, s1, s2, s3);
  for (; k < n; ++k) s += (out[k] = g[k] * c * b[k] + q[k] * B);
  return s;
}

// x = a[k] g[k] (a[k] itself where g = 1: unit), out[k] = x c for k < n; returns the sum of x,
// with four two-double accumulators (element k in accumulator (k mod 8) / 2).
template <bool unit>
inline double continue_sum(const double* __restrict a, const double* __restrict g, double c,
                           double* __restrict out, std::size_t n) {
  const v2d cv = {c, c};
  v2d G0 = {0, 0}, G1 = {0, 0}, G2 = {0, 0}, G3 = {0, 0};
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const v2d x0 = unit ? load2(a + k) : load2(a + k) * load2(g + k);
    const v2d x1 = unit ? load2(a + k + 2) : load2(a + k + 2) * load2(g + k + 2);
    const v2d x2 = unit ? load2(a + k + 4) : load2(a + k + 4) * load2(g + k + 4);
    const v2d x3 = unit ? load2(a + k + 6) : load2(a + k + 6) * load2(g + k + 6);
    store2(out + k, x0 * cv);
    store2(out + k + 2, x1 * cv);
    store2(out + k + 4, x2 * cv);
    store2(out + k + 6, x3 * cv);
    G0 += x0;
    G1 += x1;
    G2 += x2;
    G3 += x3;
  }
  double G = hsum(G0, G1, G2, G3);
  for (; k < n; ++k) {
    const double x = unit ? a[k] : a[k] * g[k];
    out[k] = x * c;
    G += x;
  }
  return G;
}

inline double dot_range(const double* a, const double* b, std::size_t n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += a[k] * b[k];
    s1 += a[k + 1] * b[k + 1];
    s2 += a[k + 2] * b[k + 2];
    s3 += a[k + 3] * b[k + 3];
  }
  for (; k < n; ++k) s0 += a[k] * b[k];
  return (s0 + s1) + (s2 + s3);
}

// dot_range of C ranges (offset, length) of a and b at once, the same numbers: each keeps its
// four sums (element k in sum k mod 4, here two lanes of two two-double vectors), and the
// ranges' independent sums overlap in the pipeline instead of waiting on one another.
template <int C, bool unit>
inline void dot_ranges(const double* a, const double* b,
                       const std::pair<std::size_t, std::size_t>* ranges, double* out) {
  v2d lo[C], hi[C];  // (s0, s1) and (s2, s3) of each range
  std::size_t common = ranges[0].second;
  for (int j = 0; j < C; ++j) {
    lo[j] = v2d{0, 0};
    hi[j] = v2d{0, 0};
    common = std::min(common, ranges[j].second);
  }
  common = common / 4 * 4;
  for (std::size_t k = 0; k < common; k += 4)
    for (int j = 0; j < C; ++j) {
      const double* x = a + ranges[j].first + k;
      const double* y = b + ranges[j].first + k;
      lo[j] += unit ? load2(x) : load2(x) * load2(y);
      hi[j] += unit ? load2(x + 2) : load2(x + 2) * load2(y + 2);
    }
  for (int j = 0; j < C; ++j) {
    const double* x = a + ranges[j].first;
    const double* y = b + ranges[j].first;
    const std::size_t n = ranges[j].second;
    std::size_t k = common;
    for (; k + 4 <= n; k += 4) {
      lo[j] += unit ? load2(x + k) : load2(x + k) * load2(y + k);
      hi[j] += unit ? load2(x + k + 2) : load2(x + k + 2) * load2(y + k + 2);
    }
    double s0 = lo[j][0];
    for (; k < n; ++k) s0 += unit ? x[k] : x[k] * y[k];
    out[j] = (s0 + lo[j][1]) + (hi[j][0] + hi[j][1]);
  }
}

// sum over the ranges, in their order, of dot_range(a + offset, b + offset, length); unit: b = 1
// over every range.
template <bool unit>
inline double sum_of_dots(const double* a, const double* b,
                          const std::vector<std::pair<std::size_t, std::size_t>>& ranges) {
  double num = 0, d[4];
  for (std::size_t r = 0; r < ranges.size(); r += 4) {
    const std::size_t n = std::min<std::size_t>(4, ranges.size() - r);
    switch (n) {
      case 4:
        dot_ranges<4, unit>(a, b, ranges.data() + r, d);
        break;
      case 3:
        dot_ranges<3, unit>(a, b, ranges.data() + r, d);
        break;
      case 2:
        dot_ranges<2, unit>(a, b, ranges.data() + r, d);
        break;
      default:
        dot_ranges<1, unit>(a, b, ranges.data() + r, d);
        break;
    }
    for (std::size_t j = 0; j < n; ++j) num += d[j];
  }
  return num;
}

}  // namespace maherp::runtime::filter_detail::kernels
