// The semantic rules of the runtime tables: indices, sizes, probabilities, hazards, symmetry.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "maherp/runtime/tables_json.hpp"
#include "tables_detail.hpp"

namespace maherp::runtime {

namespace {

using detail::at;
using detail::bad_field;
std::string at2(const std::string& base, std::size_t i, std::size_t j) {
  return at(at(base, i), j);
}

// The pointer is built only on failure: validation runs over every entry of large tables.
template <class Where>
void probability(double p, Where&& where) {
  if (std::isfinite(p) && p >= 0 && p <= 1) return;
  if (!std::isfinite(p)) throw bad_field{where(), "is not a finite number"};
  if (p < 0) throw bad_field{where(), fmt::format("probability {} is negative", p)};
  throw bad_field{where(), fmt::format("probability {} is above 1", p)};
}

// Entries [begin, begin + n) of v are probabilities summing to 1; pointers `where/k`.
void distribution(const std::vector<double>& v, std::size_t begin, std::size_t n,
                  const std::string& where, const char* what) {
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    probability(v[begin + k], [&] { return at(where, k); });
    sum += v[begin + k];
  }
  if (std::abs(sum - 1.0) > tables_sum_tolerance) {
    throw bad_field{where, fmt::format("{} sums to {:.12g}, not 1", what, sum)};
  }
}

void check_label_index(const tables& t, int i, const std::string& where) {
  if (i < 0 || static_cast<std::size_t>(i) >= t.labels.size()) {
    throw bad_field{where, fmt::format("label index {} is out of range (there are {} labels)", i,
                                       t.labels.size())};
  }
}

void check_mask(relation_mask m, const std::string& where) {
  if (m > all_relations)
    throw bad_field{where, fmt::format("{} is not a relation mask (13 bits, at most 8191)", m)};
}

void check_duration(const duration_table& d, const std::string& w) {
  if (d.min < 1) throw bad_field{at(w, "min"), fmt::format("{} is below 1 sample", d.min)};
  if (d.max < d.min)
    throw bad_field{at(w, "max"), fmt::format("{} is below min ({})", d.max, d.min)};
  const std::int64_t width = std::int64_t{d.max} - d.min + 1;
  if (width > tables_max_support) {
    throw bad_field{at(w, "max"), fmt::format("the support has {} samples; at most {}", width,
                                              tables_max_support)};
  }
  const auto n = static_cast<std::size_t>(width);
  for (const auto& [name, v] :
       {std::pair{"pmf", &d.pmf}, std::pair{"survival", &d.survival},
        std::pair{"hazard", &d.hazard}, std::pair{"log_pmf", &d.log_pmf},
        std::pair{"log_survival", &d.log_survival}, std::pair{"log_hazard", &d.log_hazard}}) {
    if (v->size() != n) {
      throw bad_field{at(w, name), fmt::format("has {} entries, but the support [{}, {}] needs {}",
                                               v->size(), d.min, d.max, n)};
    }
  }
  distribution(d.pmf, 0, n, at(w, "pmf"), "the pmf");
  // S(d) = sum_{k >= d} p(k) and h(d) S(d) = p(d), both to the tolerance; h(max) = 1 exactly.
  double tail = 0;
  for (std::size_t k = n; k-- > 0;) {
    tail += d.pmf[k];
    auto sw = [&] { return at(at(w, "survival"), k); };
    auto hw = [&] { return at(at(w, "hazard"), k); };
    probability(d.survival[k], sw);
    if (std::abs(d.survival[k] - tail) > tables_sum_tolerance) {
      throw bad_field{sw(), fmt::format("S(d) = {:.12g}, but the pmf gives P(D >= {}) = {:.12g}",
                                        d.survival[k], d.min + static_cast<int>(k), tail)};
    }
    const double h = d.hazard[k];
    if (!std::isfinite(h)) throw bad_field{hw(), "is not a finite number"};
    if (h < 0 || h > 1) throw bad_field{hw(), fmt::format("hazard {} is outside [0, 1]", h)};
    if (k + 1 == n && h != 1.0) {
      throw bad_field{
          hw(),
          fmt::format("the hazard at the end of the support must be exactly 1, not {:.17g}", h)};
    }
    if (k + 1 < n && std::abs(h * d.survival[k] - d.pmf[k]) > tables_sum_tolerance) {
      throw bad_field{
          hw(), fmt::format("h(d) = {:.12g} disagrees with p(d) / S(d) = {:.12g} / {:.12g}", h,
                            d.pmf[k], d.survival[k])};
    }
  }
}

void check_rule(const tables& t, const pair_rule& r, const std::string& w, bool soft) {
  check_label_index(t, r.a, at(w, "a"));
  check_label_index(t, r.b, at(w, "b"));
  check_mask(r.relations, at(w, "relations"));
  if (!std::isfinite(r.confidence) || r.confidence <= 0.5 || r.confidence > 1 ||
      (soft && r.confidence >= 1)) {
    throw bad_field{at(w, "confidence"), fmt::format("confidence {} is outside {}", r.confidence,
                                                     soft ? "(0.5, 1) (a soft rule)" : "(0.5, 1]")};
  }
}

// converse_mask of every 13-bit mask, built once: the check below looks up L² / 2 of them.
const std::vector<relation_mask>& converse_table() {
  static const std::vector<relation_mask> table = [] {
    std::vector<relation_mask> t(std::size_t{all_relations} + 1);
    for (std::size_t r = 0; r <= all_relations; ++r)
      t[r] = converse_mask(static_cast<relation_mask>(r));
    return t;
  }();
  return table;
}

// Whether every entry is a mask and m[j][i] = converse(m[i][j]), walked in square tiles so that
// the column reads stay in cache (an L × L table of 1000+ labels is megabytes).
bool symmetric_masks(const std::vector<relation_mask>& m, std::size_t n) {
  const auto& conv = converse_table();
  constexpr std::size_t tile = 64;
  for (std::size_t i0 = 0; i0 < n; i0 += tile) {
    for (std::size_t j0 = i0; j0 < n; j0 += tile) {
      const std::size_t i1 = std::min(n, i0 + tile), j1 = std::min(n, j0 + tile);
      for (std::size_t i = i0; i < i1; ++i) {
        for (std::size_t j = std::max(i, j0); j < j1; ++j) {
          const relation_mask a = m[i * n + j], b = m[j * n + i];
          if (a > all_relations || b > all_relations || b != conv[a]) return false;
        }
      }
    }
  }
  return true;
}

void check_symmetric(const std::vector<relation_mask>& m, std::size_t n, const std::string& where) {
  // The ordered walk below names the first bad entry; it runs only when there is one.
  if (symmetric_masks(m, n)) return;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i; j < n; ++j) {
      if (m[i * n + j] > all_relations) check_mask(m[i * n + j], at2(where, i, j));
      if (m[j * n + i] > all_relations) check_mask(m[j * n + i], at2(where, j, i));
      if (m[j * n + i] != converse_mask(m[i * n + j])) {
        throw bad_field{at2(where, j, i),
                        fmt::format("is {}, but the converse of [{}][{}] = {} is {}: the masks "
                                    "must be converse-symmetric",
                                    m[j * n + i], i, j, m[i * n + j], converse_mask(m[i * n + j]))};
      }
    }
  }
}

void check_unique_names(const std::vector<std::string>& names, const std::string& base,
                        std::string_view key, const char* what) {
  std::set<std::string_view> seen;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string w = key.empty() ? at(base, k) : at(at(base, k), key);
    if (names[k].empty()) throw bad_field{w, fmt::format("a {} needs a name", what)};
    if (!seen.insert(names[k]).second)
      throw bad_field{w, fmt::format("{} '{}' is listed twice", what, names[k])};
  }
}

void validate(const tables& t) {
  if (t.task.empty()) throw bad_field{"/task", "the task needs a name"};
  if (!std::isfinite(t.dt) || !(t.dt > 0))
    throw bad_field{"/dt", fmt::format("dt = {} s is not a positive duration", t.dt)};
  if (!t.source_hash.empty() &&
      (t.source_hash.size() != 16 ||
       !std::all_of(t.source_hash.begin(), t.source_hash.end(),
                    [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }))) {
    throw bad_field{"/source/fnv1a64", "must be 16 lower-case hex digits"};
  }
  {
    std::vector<std::string> names;
    for (const auto& c : t.channels) names.push_back(c.name);
    check_unique_names(names, "/observation/channels", "name", "channel");
  }
  const std::size_t L = t.labels.size();
  if (L > tables_max_labels)
    throw bad_field{"/labels", fmt::format("has {} labels; at most {}", L, tables_max_labels)};
  {
    std::vector<std::string> names;
    for (const auto& l : t.labels) names.push_back(l.name);
    check_unique_names(names, "/labels", "name", "label");
    names.clear();
    for (const auto& s : t.streams) names.push_back(s.name);
    check_unique_names(names, "/streams", "name", "stream");
    names.clear();
    for (const auto& l : t.levels) names.push_back(l.name);
    check_unique_names(names, "/levels", "name", "level");
  }
  if (t.levels.empty()) throw bad_field{"/levels", "there must be at least level 0"};

  // Levels: numbered 0..H in order, each listing exactly its labels in index order.
  for (std::size_t h = 0; h < t.levels.size(); ++h) {
    const auto& lv = t.levels[h];
    const std::string w = at("/levels", h);
    if (lv.index != static_cast<int>(h))
      throw bad_field{at(w, "index"),
                      fmt::format("is {}, but levels are numbered 0, 1, ... in order; expected {}",
                                  lv.index, h)};
    std::vector<int> expected;
    for (std::size_t i = 0; i < L; ++i)
      if (t.labels[i].level == static_cast<int>(h)) expected.push_back(static_cast<int>(i));
    if (lv.labels != expected) {
      for (std::size_t k = 0; k < lv.labels.size(); ++k)
        check_label_index(t, lv.labels[k], at(at(w, "labels"), k));
      throw bad_field{
          at(w, "labels"),
          fmt::format("must list the {} labels of level {} in index order", expected.size(), h)};
    }
    if (h == 0 && !lv.composition.empty())
      throw bad_field{at(w, "composition"), "level 0 has no composition table"};
    for (std::size_t k = 0; k < lv.composition.size(); ++k) {
      const std::string rw = at(at(w, "composition"), k);
      const auto& r = lv.composition[k];
      check_rule(t, r, rw, false);
      for (auto [key, li] : {std::pair{"a", r.a}, std::pair{"b", r.b}}) {
        if (t.labels[static_cast<std::size_t>(li)].level != static_cast<int>(h) - 1) {
          throw bad_field{at(rw, key),
                          fmt::format("'{}' is not a label of level {}",
                                      t.labels[static_cast<std::size_t>(li)].name, h - 1)};
        }
      }
    }
  }

  // Labels.
  for (std::size_t i = 0; i < L; ++i) {
    const auto& l = t.labels[i];
    const std::string w = at("/labels", i);
    if (l.level < 0 || static_cast<std::size_t>(l.level) >= t.levels.size()) {
      throw bad_field{at(w, "level"), fmt::format("level {} does not exist", l.level)};
    }
    if (l.level == 0) {
      if (l.stream < 0 || static_cast<std::size_t>(l.stream) >= t.streams.size()) {
        throw bad_field{at(w, "stream"), "a level-0 label must be on one of the streams"};
      }
      if (l.composite >= 0)
        throw bad_field{at(w, "level"),
                        fmt::format("'{}' is a composite, but is on level 0", l.name)};
    } else {
      if (l.stream >= 0) throw bad_field{at(w, "stream"), "a composite has no stream (null)"};
      if (l.composite < 0 || static_cast<std::size_t>(l.composite) >= t.composites.size() ||
          t.composites[static_cast<std::size_t>(l.composite)].label != static_cast<int>(i)) {
        throw bad_field{at(w, "name"),
                        fmt::format("label '{}' of level {} has no composite", l.name, l.level)};
      }
    }
    check_duration(l.duration, at(w, "duration"));
  }

  // Streams: each lists exactly its level-0 labels, with normalised initial and rows.
  for (std::size_t s = 0; s < t.streams.size(); ++s) {
    const auto& st = t.streams[s];
    const std::string w = at("/streams", s);
    std::set<int> seen;
    for (std::size_t k = 0; k < st.labels.size(); ++k) {
      const std::string lw = at(at(w, "labels"), k);
      check_label_index(t, st.labels[k], lw);
      const auto& l = t.labels[static_cast<std::size_t>(st.labels[k])];
      if (l.level != 0 || l.stream != static_cast<int>(s)) {
        throw bad_field{lw,
                        fmt::format("'{}' is not a level-0 label of stream '{}'", l.name, st.name)};
      }
      if (!seen.insert(st.labels[k]).second)
        throw bad_field{lw, fmt::format("'{}' is listed twice", l.name)};
    }
    for (std::size_t i = 0; i < L; ++i) {
      if (t.labels[i].level == 0 && t.labels[i].stream == static_cast<int>(s) &&
          !seen.count(static_cast<int>(i))) {
        throw bad_field{at(w, "labels"), fmt::format("label '{}' is on this stream but not listed",
                                                     t.labels[i].name)};
      }
    }
    const std::size_t n = st.labels.size();
    if (st.initial.size() != n)
      throw bad_field{at(w, "initial"), fmt::format("has {} entries, but the stream has {} labels",
                                                    st.initial.size(), n)};
    if (st.transitions.size() != n * (n + 1)) {
      throw bad_field{at(w, "transitions"), fmt::format("has {} entries, but {} × {} are needed",
                                                        st.transitions.size(), n, n + 1)};
    }
    if (n > 0) distribution(st.initial, 0, n, at(w, "initial"), "the initial distribution");
    for (std::size_t i = 0; i < n; ++i) {
      distribution(
          st.transitions, i * (n + 1), n + 1, at(at(w, "transitions"), i),
          fmt::format("the row of '{}'", t.labels[static_cast<std::size_t>(st.labels[i])].name)
              .c_str());
    }
  }

  // Admissible masks and soft weights.
  if (t.admissible.masks.size() != L * L) {
    throw bad_field{"/admissible/masks", fmt::format("has {} entries, but {} × {} are needed",
                                                     t.admissible.masks.size(), L, L)};
  }
  check_symmetric(t.admissible.masks, L, "/admissible/masks");
  for (std::size_t k = 0; k < t.admissible.soft.size(); ++k) {
    const auto& r = t.admissible.soft[k];
    const std::string w = at("/admissible/soft", k);
    check_rule(t, r, w, true);
    if (r.a > r.b)
      throw bad_field{at(w, "b"),
                      "each soft pair is listed once, with a at or before b in label order"};
    if (k > 0 &&
        std::pair{t.admissible.soft[k - 1].a, t.admissible.soft[k - 1].b} >= std::pair{r.a, r.b}) {
      throw bad_field{w, "soft pairs must be sorted by label index and listed once"};
    }
    if (r.a == r.b && converse_mask(r.relations) != r.relations) {
      throw bad_field{at(w, "relations"),
                      "a label paired with itself needs a converse-symmetric relation"};
    }
  }

  // Composites.
  for (std::size_t c = 0; c < t.composites.size(); ++c) {
    const auto& co = t.composites[c];
    const std::string w = at("/composites", c);
    check_label_index(t, co.label, at(w, "name"));
    const auto& lab = t.labels[static_cast<std::size_t>(co.label)];
    if (lab.name != co.name || lab.composite != static_cast<int>(c)) {
      throw bad_field{at(w, "name"),
                      fmt::format("composite '{}' does not match label '{}'", co.name, lab.name)};
    }
    if (co.level < 1 || co.level != lab.level) {
      throw bad_field{at(w, "level"), fmt::format("is {}, but label '{}' is on level {}", co.level,
                                                  lab.name, lab.level)};
    }
    const std::size_t S = co.slots.size();
    if (S == 0) throw bad_field{at(w, "slots"), "a composite needs at least one slot"};
    if (S > tables_max_slots)
      throw bad_field{at(w, "slots"), fmt::format("has {} slots; at most {}", S, tables_max_slots)};
    {
      std::vector<std::string> names;
      for (const auto& s : co.slots) names.push_back(s.name);
      check_unique_names(names, at(w, "slots"), "name", "slot");
    }
    for (std::size_t k = 0; k < S; ++k) {
      const std::string sw = at(at(w, "slots"), k);
      const auto& sl = co.slots[k];
      if (sl.labels.empty()) throw bad_field{at(sw, "labels"), "a slot needs at least one label"};
      std::set<int> seen;
      for (std::size_t a = 0; a < sl.labels.size(); ++a) {
        const std::string lw = at(at(sw, "labels"), a);
        check_label_index(t, sl.labels[a], lw);
        const auto& sl_lab = t.labels[static_cast<std::size_t>(sl.labels[a])];
        if (sl_lab.level != co.level - 1) {
          throw bad_field{
              lw,
              fmt::format(
                  "'{}' is on level {}, but slots of a level-{} composite hold labels of level {}",
                  sl_lab.name, sl_lab.level, co.level, co.level - 1)};
        }
        if (!seen.insert(sl.labels[a]).second)
          throw bad_field{lw, fmt::format("'{}' is listed twice", sl_lab.name)};
      }
    }
    if (co.relations.size() != S * S) {
      throw bad_field{at(w, "relations"), fmt::format("has {} entries, but {} × {} are needed",
                                                      co.relations.size(), S, S)};
    }
    for (std::size_t k = 0; k < S; ++k) {
      if (co.relations[k * S + k] != equals_mask) {
        throw bad_field{at2(at(w, "relations"), k, k),
                        fmt::format("a slot relates to itself by equals ({}) only", equals_mask)};
      }
    }
    check_symmetric(co.relations, S, at(w, "relations"));
    const std::string dw = at(w, "duration");
    if (co.duration_min < 1) throw bad_field{at(dw, "min"), "the hull lasts at least 1 sample"};
    if (co.duration_max < co.duration_min)
      throw bad_field{at(dw, "max"),
                      fmt::format("{} is below min ({})", co.duration_max, co.duration_min)};
    if (lab.duration.min != co.duration_min || lab.duration.max != co.duration_max) {
      throw bad_field{dw,
                      fmt::format("[{}, {}] differs from label '{}''s duration support [{}, {}]",
                                  co.duration_min, co.duration_max, lab.name, lab.duration.min,
                                  lab.duration.max)};
    }
  }

  // Predictors.
  for (std::size_t k = 0; k < t.predictors.size(); ++k) {
    const auto& p = t.predictors[k];
    const std::string w = at("/predictors", k);
    if (p.path.empty()) throw bad_field{at(w, "path"), "a predictor needs a model file"};
    if (p.labels.empty()) throw bad_field{at(w, "labels"), "a predictor is for at least one label"};
    for (std::size_t a = 0; a < p.labels.size(); ++a) {
      const std::string lw = at(at(w, "labels"), a);
      check_label_index(t, p.labels[a], lw);
      const int lv = t.labels[static_cast<std::size_t>(p.labels[a])].level;
      if (p.kind == predictor_kind::motion && lv != 0)
        throw bad_field{lw, "a motion predictor is for level-0 labels"};
      if (p.kind == predictor_kind::classifier &&
          lv != t.labels[static_cast<std::size_t>(p.labels[0])].level) {
        throw bad_field{lw, "the labels of one classifier belong to one level"};
      }
    }
    if (p.window < 0) throw bad_field{at(w, "window"), "must be positive"};
    if (p.horizon < 0) throw bad_field{at(w, "horizon"), "must be positive"};
  }
}

}  // namespace

std::optional<problem> validate_tables(const tables& t) {
  try {
    validate(t);
  } catch (const bad_field& b) {
    return problem{b.where, b.why};
  }
  return std::nullopt;
}

}  // namespace maherp::runtime
