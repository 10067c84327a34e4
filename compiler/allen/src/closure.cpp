// Path consistency by a weighted queue of changed edges and table composition.
#include "maherp/compiler/allen/closure.hpp"

#include <array>
#include <bit>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define MAHERP_ALLEN_X86 1
#endif

namespace maherp::compiler::allen {
namespace {

#ifdef MAHERP_ALLEN_X86
// The revision sweep with AVX-512 (BW): 32 pairs at a time, compositions by in-register table
// lookup (vpermw). For a fixed left operand a, compose(a, x) = T0[x bits 0..4] | T1[x bits 5..9] |
// T2[x bits 10..12], three tables of at most 32 entries, one register each. Each table is itself
// the union of the rows for the low 7 and the high 6 bits of a, so the per-revision set-up is two
// loads and an OR per table.
struct chunk_tables {
  // [half row][entry]: row = the 7 low bits of a (first 128 rows) or the 6 high bits (next 64)
  alignas(64) std::array<std::array<std::uint16_t, 32>, 192> t0, t1, t2;
};

const chunk_tables& chunks() {
  static const chunk_tables c = [] {
    chunk_tables t{};
    for (unsigned row = 0; row < 192; ++row) {
      const relation a{static_cast<std::uint16_t>(row < 128 ? row : (row - 128) << 7)};
      for (unsigned e = 0; e < 32; ++e) {
        t.t0[row][e] = compose(a, relation{static_cast<std::uint16_t>(e)}).bits();
        t.t1[row][e] = compose(a, relation{static_cast<std::uint16_t>(e << 5)}).bits();
        t.t2[row][e] = e < 8 ? compose(a, relation{static_cast<std::uint16_t>(e << 10)}).bits() : 0;
      }
    }
    return t;
  }();
  return c;
}

struct composer {
  __m512i t0, t1, t2;
};

__attribute__((target("avx512f,avx512bw"))) inline composer make_composer(const chunk_tables& c,
                                                                          std::uint16_t a) {
  const unsigned lo = a & 0x7Fu, hi = 128u + (a >> 7);
  return {_mm512_or_si512(_mm512_load_si512(c.t0[lo].data()), _mm512_load_si512(c.t0[hi].data())),
          _mm512_or_si512(_mm512_load_si512(c.t1[lo].data()), _mm512_load_si512(c.t1[hi].data())),
          _mm512_or_si512(_mm512_load_si512(c.t2[lo].data()), _mm512_load_si512(c.t2[hi].data()))};
}

__attribute__((target("avx512f,avx512bw"))) inline __m512i apply(const composer& c, __m512i x) {
  // vpermw reads the 5 low bits of each index; the shifts bring the next chunk there
  const __m512i p0 = _mm512_permutexvar_epi16(x, c.t0);
  const __m512i p1 = _mm512_permutexvar_epi16(_mm512_srli_epi16(x, 5), c.t1);
  const __m512i p2 = _mm512_permutexvar_epi16(_mm512_srli_epi16(x, 10), c.t2);
  return _mm512_or_si512(_mm512_or_si512(p0, p1), p2);
}

// Revises rows i and j for every k (R(i,k) ∩= a∘R(j,k), then R(j,k) ∩= ca∘R(i,k)): writes the
// masks of the entries that changed, 32 per word (changed_i, changed_j), and returns the union of
// all masks; `empty` tells whether some revised entry is empty.
__attribute__((target("avx512f,avx512bw"))) std::uint32_t sweep_avx512(
    const std::uint16_t* row_i, const std::uint16_t* row_j, int n, std::uint16_t a,
    std::uint16_t ca, std::uint16_t* new_i, std::uint16_t* new_j, std::uint32_t* changed_i,
    std::uint32_t* changed_j, bool& empty) {
  const chunk_tables& t = chunks();
  const composer comp_a = make_composer(t, a), comp_ca = make_composer(t, ca);
  std::uint32_t any = 0, any_empty = 0;
  const __m512i zero = _mm512_setzero_si512();
  for (int k = 0, w = 0; k < n; k += 32, ++w) {
    const __mmask32 live =
        n - k >= 32 ? ~__mmask32{0} : static_cast<__mmask32>((std::uint32_t{1} << (n - k)) - 1);
    const __m512i rik = _mm512_maskz_loadu_epi16(live, row_i + k);
    const __m512i rjk = _mm512_maskz_loadu_epi16(live, row_j + k);
    const __m512i nik = _mm512_and_si512(rik, apply(comp_a, rjk));
    const __m512i njk = _mm512_and_si512(rjk, apply(comp_ca, nik));
    _mm512_mask_storeu_epi16(new_i + k, live, nik);
    _mm512_mask_storeu_epi16(new_j + k, live, njk);
    const std::uint32_t ci = _mm512_mask_cmpneq_epi16_mask(live, nik, rik);
    const std::uint32_t cj = _mm512_mask_cmpneq_epi16_mask(live, njk, rjk);
    changed_i[w] = ci;
    changed_j[w] = cj;
    any |= ci | cj;
    any_empty |= _mm512_mask_cmpeq_epi16_mask(live, nik, zero) |
                 _mm512_mask_cmpeq_epi16_mask(live, njk, zero);
  }
  empty = any_empty != 0;
  return any;
}

// The same sweep with AVX2, 16 pairs per register, for processors without AVX-512. Without a
// 16-bit permute, compositions go through vpshufb, which looks up 16 bytes: compose(a, x) =
// N0[x bits 0..3] | N1[x bits 4..7] | N2[x bits 8..11] | (bit 12 of x ? a∘{bit 12} : 0), where
// each 16-entry table of 16-bit results is held as two byte tables (low and high bytes). As
// above, each table is the union of the rows for the low 7 and the high 6 bits of a.
struct nibble_tables {
  // [nibble][half row]: 16 low bytes, then 16 high bytes of compose(a_half, e << 4·nibble)
  alignas(32) std::array<std::array<std::array<std::uint8_t, 32>, 192>, 3> t;
  std::array<std::uint16_t, 192> bit12;  // compose(a_half, {bit 12})
};

const nibble_tables& nibbles() {
  static const nibble_tables c = [] {
    nibble_tables t{};
    for (unsigned row = 0; row < 192; ++row) {
      const relation a{static_cast<std::uint16_t>(row < 128 ? row : (row - 128) << 7)};
      for (unsigned k = 0; k < 3; ++k)
        for (unsigned e = 0; e < 16; ++e) {
          const std::uint16_t r =
              compose(a, relation{static_cast<std::uint16_t>(e << (4 * k))}).bits();
          t.t[k][row][e] = static_cast<std::uint8_t>(r & 0xFFu);
          t.t[k][row][16 + e] = static_cast<std::uint8_t>(r >> 8);
        }
      t.bit12[row] = compose(a, relation{std::uint16_t{1} << 12}).bits();
    }
    return t;
  }();
  return c;
}

struct nibble_composer {
  __m256i lo[3], hi[3], bit12;
};

__attribute__((target("avx2"))) inline nibble_composer make_nibble_composer(const nibble_tables& c,
                                                                            std::uint16_t a) {
  const unsigned lo = a & 0x7Fu, hi = 128u + (a >> 7);
  nibble_composer out;
  for (int k = 0; k < 3; ++k) {
    const auto* p = reinterpret_cast<const __m256i*>(c.t[static_cast<std::size_t>(k)][lo].data());
    const auto* q = reinterpret_cast<const __m256i*>(c.t[static_cast<std::size_t>(k)][hi].data());
    const __m256i v = _mm256_or_si256(_mm256_load_si256(p), _mm256_load_si256(q));
    out.lo[k] = _mm256_permute2x128_si256(v, v, 0x00);  // vpshufb looks up within 128-bit lanes
    out.hi[k] = _mm256_permute2x128_si256(v, v, 0x11);
  }
  out.bit12 = _mm256_set1_epi16(static_cast<short>(c.bit12[lo] | c.bit12[hi]));
  return out;
}

__attribute__((target("avx2"))) inline __m256i apply(const nibble_composer& c, __m256i x) {
  // index bytes: the nibble in the low byte, 0x80 (vpshufb writes 0) in the high byte
  const __m256i nibble = _mm256_set1_epi16(0x000F);
  const __m256i high_zero = _mm256_set1_epi16(static_cast<short>(0x8000));
  __m256i out = _mm256_and_si256(_mm256_srai_epi16(_mm256_slli_epi16(x, 3), 15), c.bit12);
  for (int k = 0; k < 3; ++k) {
    const __m256i shifted = k == 0 ? x : _mm256_srli_epi16(x, 4 * k);
    const __m256i idx = _mm256_or_si256(_mm256_and_si256(shifted, nibble), high_zero);
    const __m256i low = _mm256_shuffle_epi8(c.lo[k], idx);
    const __m256i high = _mm256_slli_epi16(_mm256_shuffle_epi8(c.hi[k], idx), 8);
    out = _mm256_or_si256(out, _mm256_or_si256(low, high));
  }
  return out;
}

// 32-bit mask of the 16-bit lanes of a (lanes 0..15) and b (lanes 16..31) that are all ones.
__attribute__((target("avx2"))) inline std::uint32_t lane_mask(__m256i a, __m256i b) {
  const __m256i packed = _mm256_permute4x64_epi64(_mm256_packs_epi16(a, b), 0xD8);
  return static_cast<std::uint32_t>(_mm256_movemask_epi8(packed));
}

// Same contract as sweep_avx512; new_i and new_j have room for n rounded up to 32.
__attribute__((target("avx2"))) std::uint32_t sweep_avx2(const std::uint16_t* row_i,
                                                         const std::uint16_t* row_j, int n,
                                                         std::uint16_t a, std::uint16_t ca,
                                                         std::uint16_t* new_i, std::uint16_t* new_j,
                                                         std::uint32_t* changed_i,
                                                         std::uint32_t* changed_j, bool& empty) {
  const nibble_tables& t = nibbles();
  const nibble_composer comp_a = make_nibble_composer(t, a), comp_ca = make_nibble_composer(t, ca);
  std::uint32_t any = 0, any_empty = 0;
  const __m256i zero = _mm256_setzero_si256();
  alignas(32) std::uint16_t tail_i[32], tail_j[32];
  for (int k = 0, w = 0; k < n; k += 32, ++w) {
    const std::uint16_t* pi = row_i + k;
    const std::uint16_t* pj = row_j + k;
    std::uint32_t live = ~std::uint32_t{0};
    if (n - k < 32) {  // the last, partial block: from a copy padded with universal relations
      live = (std::uint32_t{1} << (n - k)) - 1;
      for (int x = 0; x < 32; ++x) {
        tail_i[x] = x < n - k ? pi[x] : relation::all_bits;
        tail_j[x] = x < n - k ? pj[x] : relation::all_bits;
      }
      pi = tail_i;
      pj = tail_j;
    }
    __m256i ni[2], nj[2], ri[2], rj[2];
    for (int h = 0; h < 2; ++h) {
      ri[h] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pi + 16 * h));
      rj[h] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pj + 16 * h));
      ni[h] = _mm256_and_si256(ri[h], apply(comp_a, rj[h]));
      nj[h] = _mm256_and_si256(rj[h], apply(comp_ca, ni[h]));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(new_i + k + 16 * h), ni[h]);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(new_j + k + 16 * h), nj[h]);
    }
    const std::uint32_t ci =
        ~lane_mask(_mm256_cmpeq_epi16(ni[0], ri[0]), _mm256_cmpeq_epi16(ni[1], ri[1])) & live;
    const std::uint32_t cj =
        ~lane_mask(_mm256_cmpeq_epi16(nj[0], rj[0]), _mm256_cmpeq_epi16(nj[1], rj[1])) & live;
    changed_i[w] = ci;
    changed_j[w] = cj;
    any |= ci | cj;
    any_empty |= (lane_mask(_mm256_cmpeq_epi16(ni[0], zero), _mm256_cmpeq_epi16(ni[1], zero)) |
                  lane_mask(_mm256_cmpeq_epi16(nj[0], zero), _mm256_cmpeq_epi16(nj[1], zero))) &
                 live;
  }
  empty = any_empty != 0;
  return any;
}

bool supports(closure_kernel k) {
  __builtin_cpu_init();
  switch (k) {
    case closure_kernel::portable:
      return true;
    case closure_kernel::avx2:
      return __builtin_cpu_supports("avx2");
    case closure_kernel::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
  }
  return false;
}
#else
bool supports(closure_kernel k) {
  return k == closure_kernel::portable;
}
#endif

}  // namespace

bool path_consistency::kernel_available(closure_kernel k) {
  static const std::array<bool, 3> available = {supports(closure_kernel::portable),
                                                supports(closure_kernel::avx2),
                                                supports(closure_kernel::avx512)};
  const auto i = static_cast<std::size_t>(k);
  return i < available.size() && available[i];
}

closure_kernel path_consistency::best_kernel() {
  if (kernel_available(closure_kernel::avx512)) return closure_kernel::avx512;
  if (kernel_available(closure_kernel::avx2)) return closure_kernel::avx2;
  return closure_kernel::portable;
}

bool path_consistency::use_kernel(closure_kernel k) {
  if (!kernel_available(k)) return false;
  kernel_ = k;
  return true;
}

path_consistency::path_consistency() : kernel_(best_kernel()) {}

void path_consistency::prepare(int n) {
  n_ = n;
  // the vector sweeps write whole blocks of 32
  const auto padded = static_cast<std::size_t>(n + 31) / 32 * 32;
  if (new_i_.size() < padded) {
    new_i_.assign(padded, 0);
    new_j_.assign(padded, 0);
    changed_i_.assign(static_cast<std::size_t>(n + 31) / 32, 0);
    changed_j_.assign(static_cast<std::size_t>(n + 31) / 32, 0);
  }
  const auto cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  queue_.reserve(cells);
}

closure_result path_consistency::run(network& net) {
  prepare(net.size());
  const int n = net.size();
  const std::uint16_t* m = net.data();
  for (int i = 0; i < n; ++i)
    if (m[i * n + i] == 0) return closure_result{false, {i, i}, -1, 0, 0};
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const std::uint16_t r = m[i * n + j];
      if (r == 0) {
        queue_.clear();
        return closure_result{false, {i, j}, -1, 0, 0};
      }
      if (r != relation::all_bits) queue_.push(static_cast<std::uint32_t>(i * n + j), r);
    }
  return propagate(net, nullptr);
}

closure_result path_consistency::run(network& net, std::span<const edge> changed,
                                     std::vector<trail_entry>* trail) {
  prepare(net.size());
  const int n = net.size();
  const std::uint16_t* m = net.data();
  for (const edge& e : changed) {
    const int i = e.from < e.to ? e.from : e.to, j = e.from < e.to ? e.to : e.from;
    if (i == j) {
      if (m[i * n + i] == 0) {
        queue_.clear();
        return closure_result{false, {i, i}, -1, 0, 0};
      }
      continue;
    }
    const std::uint16_t r = m[i * n + j];
    if (r == 0) {
      queue_.clear();
      return closure_result{false, {i, j}, -1, 0, 0};
    }
    if (r != relation::all_bits) queue_.push(static_cast<std::uint32_t>(i * n + j), r);
  }
  return propagate(net, trail);
}

closure_result path_consistency::propagate(network& net, std::vector<trail_entry>* trail) {
  const auto& t = algebra();
  const int n = net.size();
  std::uint16_t* m = net.data();
  closure_result result;

  // Refines pair (x, k) to `bits` (x != k), keeping the converse and queueing the pair.
  auto refine = [&](int x, int k, std::uint16_t bits) {
    const int lo = x < k ? x : k, hi = x < k ? k : x;
    const auto idx = static_cast<std::uint32_t>(lo * n + hi);
    if (trail) trail->push_back({idx, m[idx]});
    m[x * n + k] = bits;
    m[k * n + x] =
        static_cast<std::uint16_t>(t.converse_low[bits & 0x7F] | t.converse_high[bits >> 7]);
    ++result.changes;
    queue_.push(idx, bits);
  };

  for (;;) {
    std::uint32_t idx;
    if (!queue_.pop(idx)) break;
    ++result.revisions;

    const int i = static_cast<int>(idx / static_cast<std::uint32_t>(n));
    const int j = static_cast<int>(idx % static_cast<std::uint32_t>(n));
    const std::uint16_t a = m[i * n + j];
    const std::uint16_t ca = m[j * n + i];
    if (a == relation::all_bits) continue;
    const std::uint16_t* row_i = m + i * n;
    const std::uint16_t* row_j = m + j * n;
    bool emptied = false;

    // Records that closure emptied R(x,k) through the triangle with `via`, and stops the sweep.
    auto empty_at = [&](int x, int k, int via) {
      result = closure_result{
          false, {x < k ? x : k, x < k ? k : x}, via, result.revisions, result.changes};
      emptied = true;
    };
    // Revises R(i,k) and R(j,k) for every node k, with compose_a(x) = a∘x and compose_c(x) =
    // ca∘x. First, without branches, the revised rows into scratch (for k = i and k = j the
    // formulas give back the relations unchanged: a∘ca and ca∘a contain `equals`); then, only
    // when some entry changed, the changes in order of k, stopping at the first empty one.
    auto sweep_dense = [&](auto&& compose_a, auto&& compose_c) {
      std::uint16_t* new_i = new_i_.data();
      std::uint16_t* new_j = new_j_.data();
      unsigned changed = 0, empty = 0;
      for (int k = 0; k < n; ++k) {
        const std::uint16_t rik = row_i[k], rjk = row_j[k];
        const auto nik =
            static_cast<std::uint16_t>(rik & compose_a(rjk));  // R(i,k) ∩ R(i,j)∘R(j,k)
        const auto njk =
            static_cast<std::uint16_t>(rjk & compose_c(nik));  // R(j,k) ∩ R(j,i)∘R(i,k)
        new_i[k] = nik;
        new_j[k] = njk;
        changed |= static_cast<unsigned>(nik ^ rik) | static_cast<unsigned>(njk ^ rjk);
        empty |= static_cast<unsigned>(nik == 0) | static_cast<unsigned>(njk == 0);
      }
      if (changed == 0) return;
      for (int k = 0; k < n; ++k) {
        const std::uint16_t nik = new_i[k], njk = new_j[k];
        if (nik != row_i[k]) {
          if (empty && nik == 0) return empty_at(i, k, j);
          refine(i, k, nik);
        }
        if (njk != row_j[k]) {
          if (empty && njk == 0) return empty_at(j, k, i);
          refine(j, k, njk);
        }
      }
    };

    // The same revision for rows that are mostly universal (sparse networks, early in a
    // closure): there a universal R(j,k) or R(i,k) skips its composition and the tests are
    // predictable, which beats computing every entry.
    auto sweep_sparse = [&](auto&& compose_a, auto&& compose_c) {
      for (int k = 0; k < n; ++k) {
        if (k == i || k == j) continue;
        std::uint16_t rik = row_i[k];
        const std::uint16_t rjk = row_j[k];
        if (rjk != relation::all_bits) {  // R(i,k) ∩= R(i,j)∘R(j,k)
          const auto r = static_cast<std::uint16_t>(rik & compose_a(rjk));
          if (r != rik) {
            if (r == 0) return empty_at(i, k, j);
            refine(i, k, r);
            rik = r;
          }
        }
        if (rik != relation::all_bits) {  // R(j,k) ∩= R(j,i)∘R(i,k)
          const auto r = static_cast<std::uint16_t>(rjk & compose_c(rik));
          if (r != rjk) {
            if (r == 0) return empty_at(j, k, i);
            refine(j, k, r);
          }
        }
      }
    };
#ifdef MAHERP_ALLEN_X86
    if (kernel_ != closure_kernel::portable) {
      // Same revisions, same order of changes as sweep_dense below.
      bool empty = false;
      const auto sweep = kernel_ == closure_kernel::avx512 ? sweep_avx512 : sweep_avx2;
      if (sweep(row_i, row_j, n, a, ca, new_i_.data(), new_j_.data(), changed_i_.data(),
                changed_j_.data(), empty) != 0) {
        const std::uint16_t* new_i = new_i_.data();
        const std::uint16_t* new_j = new_j_.data();
        for (int w = 0; w * 32 < n && !emptied; ++w) {
          const std::uint32_t ci = changed_i_[static_cast<std::size_t>(w)];
          const std::uint32_t cj = changed_j_[static_cast<std::size_t>(w)];
          for (std::uint32_t bits = ci | cj; bits != 0; bits &= bits - 1) {
            const int lane = std::countr_zero(bits);
            const int k = w * 32 + lane;
            if ((ci >> lane) & 1u) {
              if (empty && new_i[k] == 0) {
                empty_at(i, k, j);
                break;
              }
              refine(i, k, new_i[k]);
            }
            if ((cj >> lane) & 1u) {
              if (empty && new_j[k] == 0) {
                empty_at(j, k, i);
                break;
              }
              refine(j, k, new_j[k]);
            }
          }
        }
      }
      if (emptied) {
        queue_.clear();
        return result;
      }
      continue;
    }
#endif
    // Which one: the sparse loop when at least 90 % of the entries of both rows are universal
    // (counted by a loop the compiler vectorises).
    int universal = 0;
    for (int k = 0; k < n; ++k)
      universal += static_cast<int>(row_i[k] == relation::all_bits) +
                   static_cast<int>(row_j[k] == relation::all_bits);
    // (90 %: on model A networks the best of 50 to 100 % at n = 100 and n = 500, d = 4 to 14.)
    const bool sparse = universal * 10 >= 2 * n * 9;

    // Composition with the fixed left operands a = R(i,j) and ca = R(j,i): compose(a, x) =
    // lo[x & 0x7F] | hi[x >> 7], the four sub-table rows merged into two, so the sweep does two
    // lookups per composition instead of four.
    {
      const std::uint16_t* a_ll = &t.ll[(a & 0x7Fu) * 128];
      const std::uint16_t* a_hl = &t.hl[(a >> 7) * 128];
      const std::uint16_t* c_ll = &t.ll[(ca & 0x7Fu) * 128];
      const std::uint16_t* c_hl = &t.hl[(ca >> 7) * 128];
      for (int x = 0; x < 128; ++x) {
        a_lo_[x] = static_cast<std::uint16_t>(a_ll[x] | a_hl[x]);
        c_lo_[x] = static_cast<std::uint16_t>(c_ll[x] | c_hl[x]);
      }
      const std::uint16_t* a_lh = &t.lh[(a & 0x7Fu) * 64];
      const std::uint16_t* a_hh = &t.hh[(a >> 7) * 64];
      const std::uint16_t* c_lh = &t.lh[(ca & 0x7Fu) * 64];
      const std::uint16_t* c_hh = &t.hh[(ca >> 7) * 64];
      for (int x = 0; x < 64; ++x) {
        a_hi_[x] = static_cast<std::uint16_t>(a_lh[x] | a_hh[x]);
        c_hi_[x] = static_cast<std::uint16_t>(c_lh[x] | c_hh[x]);
      }
      const std::uint16_t* a_lo = a_lo_;
      const std::uint16_t* a_hi = a_hi_;
      const std::uint16_t* c_lo = c_lo_;
      const std::uint16_t* c_hi = c_hi_;
      auto compose_a = [a_lo, a_hi](unsigned x) {
        return static_cast<std::uint16_t>(a_lo[x & 0x7Fu] | a_hi[x >> 7]);
      };
      auto compose_c = [c_lo, c_hi](unsigned x) {
        return static_cast<std::uint16_t>(c_lo[x & 0x7Fu] | c_hi[x >> 7]);
      };
      if (sparse)
        sweep_sparse(compose_a, compose_c);
      else
        sweep_dense(compose_a, compose_c);
    }
    if (emptied) {
      queue_.clear();
      return result;
    }
  }
  return result;
}

closure_result close(network& net) {
  path_consistency pc;
  return pc.run(net);
}

void undo(network& net, std::vector<trail_entry>& trail, std::size_t mark) {
  const int n = net.size();
  std::uint16_t* m = net.data();
  const auto& t = algebra();
  while (trail.size() > mark) {
    const trail_entry e = trail.back();
    trail.pop_back();
    const auto i = e.index / static_cast<std::uint32_t>(n),
               j = e.index % static_cast<std::uint32_t>(n);
    m[i * n + j] = e.old_bits;
    m[j * n + i] = static_cast<std::uint16_t>(t.converse_low[e.old_bits & 0x7F] |
                                              t.converse_high[e.old_bits >> 7]);
  }
}

}  // namespace maherp::compiler::allen
