// Pass: per-stream transitions (rows, sums, initial, end, admissibility, reachability).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "context.hpp"

namespace maherp::compiler::detail {

namespace {

std::optional<double> probability_value(context& cx, const ast::probability& p) {
  double v = p.numerator.value;
  if (p.denominator) {
    if (!(p.denominator->value > 0)) {
      cx.error("E0517", p.where, fmt::format("the fraction {}/{} has no positive denominator", p.numerator.text,
                                             p.denominator->text));
      return std::nullopt;
    }
    v /= p.denominator->value;
  }
  if (!std::isfinite(v) || v < 0 || v > 1) {
    cx.error("E0507", p.where, fmt::format("probability {} is outside [0, 1]", p.denominator
                                                                                  ? p.numerator.text + "/" + p.denominator->text
                                                                                  : p.numerator.text));
    return std::nullopt;
  }
  return v;
}

// Which transitions block describes each stream.
struct placed_blocks {
  std::vector<const ast::transitions*> of_stream;
  // A block whose stream is unknown or unnamed describes some stream: no "has no transitions"
  // warning then.
  bool unplaced = false;
};

placed_blocks place_blocks(context& cx) {
  const std::size_t ns = cx.m.streams.size();
  placed_blocks out{.of_stream = std::vector<const ast::transitions*>(ns, nullptr)};
  for (const auto* t : items_of<ast::transitions>(cx.task)) {
    int s = -1;
    if (t->stream) {
      s = find_stream(cx, *t->stream, "E0501");
      if (s < 0) {
        out.unplaced = true;
        continue;
      }
    } else if (ns == 1) {
      s = 0;
    } else {
      cx.error("E0503", t->where,
               fmt::format("the task has {} streams: say which one these transitions describe, e.g. 'transitions on "
                           "{} {{'",
                           ns, cx.m.streams[0].name));
      out.unplaced = true;
      continue;
    }
    if (const auto* first = out.of_stream[s]) {
      auto& d = cx.error("E0502", t->where,
                         fmt::format("stream '{}' already has a transitions block; merge them", cx.m.streams[s].name));
      context::note(d, first->where, "the first block is here");
      continue;
    }
    out.of_stream[s] = t;
  }
  return out;
}

// One stream's labels as the rows and columns of its transitions (column n is `end`).
struct stream_view {
  const stream_model& stream;
  std::size_t n;
  std::vector<std::string> label_names;

  stream_view(const context& cx, const stream_model& s) : stream(s), n(s.labels.size()) {
    for (int li : s.labels) label_names.push_back(cx.m.labels[li].name);
  }
  int local_index(std::string_view name) const {
    for (std::size_t i = 0; i < n; ++i)
      if (label_names[i] == name) return static_cast<int>(i);
    return -1;
  }
};

// The label a row starts from, or -1 after reporting why it is not on this stream.
int row_source(context& cx, const stream_view& sv, const ast::transition_row& row) {
  int from = sv.local_index(row.from.name);
  if (from >= 0) return from;
  auto it = cx.label_index.find(row.from.name);
  if (it == cx.label_index.end()) {
    cx.error("E0512", row.from.where,
             fmt::format("unknown label '{}'{}", row.from.name, suggestion(row.from.name, sv.label_names)));
  } else {
    const auto& lab = cx.m.labels[it->second];
    cx.error("E0512", row.from.where,
             lab.level != 0 ? fmt::format("'{}' is a level-{} composite; transitions are between level-0 labels",
                                          row.from.name, lab.level)
                            : fmt::format("label '{}' is on stream '{}', not on '{}'", row.from.name,
                                          lab.stream >= 0 ? cx.m.streams[lab.stream].name : "?", sv.stream.name));
  }
  return -1;
}

// The column a target goes to, or -1 after reporting why it cannot.
int target_column(context& cx, const stream_view& sv, const ast::transition_row& row, const ast::target& tg) {
  if (tg.is_end) {
    if (!row.is_initial) return static_cast<int>(sv.n);
    cx.error("E0509", tg.label.where, "'initial' cannot go to 'end': a stream starts with a label");
    return -1;
  }
  int to = sv.local_index(tg.label.name);
  if (to >= 0) return to;
  auto it = cx.label_index.find(tg.label.name);
  if (it == cx.label_index.end()) {
    cx.error("E0509", tg.label.where,
             fmt::format("unknown label '{}'{}", tg.label.name, suggestion(tg.label.name, sv.label_names)));
  } else if (cx.m.labels[it->second].level != 0) {
    cx.error("E0509", tg.label.where,
             fmt::format("'{}' is a composite; transition targets are level-0 labels or 'end'", tg.label.name));
  } else {
    const auto& lab = cx.m.labels[it->second];
    cx.error("E0509", tg.label.where,
             fmt::format("label '{}' is on stream '{}', not on '{}'", tg.label.name,
                         lab.stream >= 0 ? cx.m.streams[lab.stream].name : "?", sv.stream.name));
  }
  return -1;
}

// A row's probabilities by column, and the target that set each one.
struct row_values {
  std::vector<double> p;
  std::vector<const ast::target*> target;
};

// Reads a row's targets; nullopt when one is wrong or they do not sum to 1 (reported).
std::optional<row_values> read_targets(context& cx, const stream_view& sv, const ast::transition_row& row) {
  row_values out{.p = std::vector<double>(sv.n + 1, 0.0), .target = std::vector<const ast::target*>(sv.n + 1, nullptr)};
  double sum = 0;
  bool ok = true;
  for (const auto& tg : row.targets) {
    const int to = target_column(cx, sv, row, tg);
    if (to < 0) {
      ok = false;
      continue;
    }
    if (const auto* first = out.target[to]) {
      auto& d = cx.error("E0508", tg.label.where,
                         fmt::format("'{}' is listed twice in this row; give each target once", tg.label.name));
      context::note(d, first->where, "first listed here");
      ok = false;
      continue;
    }
    out.target[to] = &tg;
    auto p = probability_value(cx, tg.prob);
    if (!p) {
      ok = false;
      continue;
    }
    out.p[to] = *p;
    sum += *p;
  }
  if (ok && std::abs(sum - 1.0) > 1e-9) {
    cx.error("E0506", row.where,
             fmt::format("the probabilities of {} sum to {:.10g}, not 1",
                         row.is_initial ? std::string("'initial'") : "'" + row.from.name + "'", sum));
    ok = false;
  }
  if (!ok) return std::nullopt;
  return out;
}

// l' -> l with p > 0 means a segment of l' meets one of l: the admissible rules must allow it.
void check_meets_admitted(context& cx, const stream_view& sv, const ast::transition_row& row, int from,
                          const row_values& values) {
  for (std::size_t j = 0; j < sv.n; ++j) {
    if (values.p[j] <= 0) continue;
    int a = sv.stream.labels[from], b = sv.stream.labels[j];
    relation adm = cx.m.admissible_hard(a, b);
    if (adm.contains(allen::basic::meets)) continue;
    bool reversed = false;
    const rule_model* r = cx.m.admissible_rule(a, b, &reversed);
    const std::string& to = cx.m.labels[b].name;
    auto& d = cx.error("E0513", values.target[j]->where,
                       fmt::format("'{} -> {}' means a segment of '{}' meets one of '{}', but the admissible "
                                   "relations of ({}, {}) exclude 'meets'; set its probability to 0 or admit "
                                   "'meets'",
                                   row.from.name, to, row.from.name, to, row.from.name, to));
    if (r) context::note(d, r->where, "the admissible rule is here");
  }
}

// W0514: labels no path of transitions with p > 0 leads to from `initial`.
void warn_unreachable(context& cx, const stream_view& sv, const transitions_model& tm) {
  const std::size_t n = sv.n;
  std::vector<char> reached(n, 0);
  std::vector<std::size_t> todo;
  for (std::size_t j = 0; j < n; ++j)
    if (tm.initial[j] > 0) reached[j] = 1, todo.push_back(j);
  while (!todo.empty()) {
    std::size_t i = todo.back();
    todo.pop_back();
    for (std::size_t j = 0; j < n; ++j)
      if (tm.rows[i][j] > 0 && !reached[j]) reached[j] = 1, todo.push_back(j);
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (reached[j]) continue;
    const auto& lab = cx.m.labels[sv.stream.labels[j]];
    cx.warning("W0514", lab.where,
               fmt::format("label '{}' can never occur: no path of transitions leads to it from 'initial'", lab.name));
  }
}

// A stream without a block: every label may start it and follow any label with equal probability.
void uniform_default(context& cx, const stream_view& sv, bool unplaced_block, transitions_model& tm) {
  const std::size_t n = sv.n;
  if (n == 0 || unplaced_block) return;
  cx.warning("W0515", sv.stream.where,
             fmt::format("stream '{}' has no transitions: every label may start it and follow any label with "
                         "equal probability; add 'transitions on {} {{ ... }}' to say otherwise",
                         sv.stream.name, sv.stream.name));
  for (std::size_t i = 0; i < n; ++i) {
    tm.initial[i] = 1.0 / static_cast<double>(n);
    for (std::size_t j = 0; j < n; ++j) tm.rows[i][j] = 1.0 / static_cast<double>(n);
  }
}

// The block of one stream: one `initial` row and one row per label, each summing to 1.
void read_block(context& cx, const stream_view& sv, const ast::transitions& t, transitions_model& tm) {
  const std::size_t n = sv.n;
  tm.declared = true;
  tm.where = t.where;
  const ast::transition_row* initial = nullptr;
  std::vector<const ast::transition_row*> row_of(n, nullptr);
  for (const auto& row : t.rows) {
    int from = -1;
    if (row.is_initial) {
      if (initial) {
        auto& d = cx.error("E0505", row.where, "'initial' is given twice in this block; keep one row");
        context::note(d, initial->where, "the first is here");
        continue;
      }
      initial = &row;
    } else {
      from = row_source(cx, sv, row);
      if (from < 0) continue;
      if (row_of[from]) {
        auto& d = cx.error("E0511", row.from.where, fmt::format("label '{}' has two rows; merge them", row.from.name));
        context::note(d, row_of[from]->where, "the first row is here");
        continue;
      }
      row_of[from] = &row;
    }
    auto values = read_targets(cx, sv, row);
    if (!values) continue;
    if (row.is_initial) {
      std::copy_n(values->p.begin(), n, tm.initial.begin());
    } else {
      tm.rows[from] = values->p;
      check_meets_admitted(cx, sv, row, from, *values);
    }
  }
  if (!initial) {
    cx.error("E0504", t.where,
             fmt::format("transitions of stream '{}' need an 'initial' row, e.g. 'initial : {} 1;'", sv.stream.name,
                         n ? sv.label_names[0] : "LABEL"));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (row_of[i]) continue;
    const auto& lab = cx.m.labels[sv.stream.labels[i]];
    auto& d = cx.error("E0510", t.where,
                       fmt::format("label '{}' on stream '{}' has no transition row; add e.g. '{} -> end 1;'", lab.name,
                                   sv.stream.name, lab.name));
    context::note(d, lab.where, "the label is declared here");
  }
  if (initial && !cx.has_errors()) warn_unreachable(cx, sv, tm);
}

// W0516: a composite whose children are on one stream and must meet, while the transition between
// them has probability 0, can never be recognised. Rows with errors were dropped: no verdict then.
void warn_unrecognisable_composites(context& cx) {
  for (const auto& c : cx.m.composites) {
    if (cx.has_errors()) return;
    for (const auto& k : c.constraints) {
      if (k.rel != relation(allen::basic::meets) && k.rel != relation(allen::basic::met_by)) continue;
      const auto& first = c.slots[k.rel == relation(allen::basic::meets) ? k.a : k.b];
      const auto& second = c.slots[k.rel == relation(allen::basic::meets) ? k.b : k.a];
      bool possible = false, same_stream = true;
      for (int x : first.labels) {
        for (int y : second.labels) {
          const auto& lx = cx.m.labels[x];
          const auto& ly = cx.m.labels[y];
          if (lx.level != 0 || ly.level != 0 || lx.stream != ly.stream || lx.stream < 0) {
            same_stream = false;
            continue;
          }
          const auto& st = cx.m.streams[lx.stream];
          auto ix = std::find(st.labels.begin(), st.labels.end(), x) - st.labels.begin();
          auto iy = std::find(st.labels.begin(), st.labels.end(), y) - st.labels.begin();
          if (cx.m.transitions.size() > static_cast<std::size_t>(lx.stream) &&
              cx.m.transitions[lx.stream].rows[ix][iy] > 0)
            possible = true;
        }
      }
      if (same_stream && !possible && !first.labels.empty() && !second.labels.empty()) {
        cx.warning("W0516", k.where,
                   fmt::format("composite '{}' can never be recognised: '{}' must meet '{}' on one stream, but the "
                               "transition between their labels has probability 0",
                               c.name, first.name, second.name));
      }
    }
  }
}

}  // namespace

void check_transitions(context& cx) {
  const placed_blocks blocks = place_blocks(cx);
  for (std::size_t s = 0; s < cx.m.streams.size(); ++s) {
    const stream_view sv(cx, cx.m.streams[s]);
    transitions_model tm;
    tm.stream = static_cast<int>(s);
    tm.initial.assign(sv.n, 0.0);
    tm.rows.assign(sv.n, std::vector<double>(sv.n + 1, 0.0));
    if (const ast::transitions* t = blocks.of_stream[s]) read_block(cx, sv, *t, tm);
    else uniform_default(cx, sv, blocks.unplaced, tm);
    cx.m.transitions.push_back(std::move(tm));
  }
  warn_unrecognisable_composites(cx);
}

}  // namespace maherp::compiler::detail
