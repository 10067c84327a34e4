// Backtracking search over split relations with incremental closure and a trail.
#include "maherp/compiler/allen/solver.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace maherp::compiler::allen {
namespace {

using clock_type = std::chrono::steady_clock;

// Luby's sequence 1 1 2 1 1 2 4 1 1 2 1 1 2 4 8 ..., for i >= 1.
std::uint64_t luby(std::uint64_t i) {
  for (;;) {
    std::uint64_t k = 1;
    while ((std::uint64_t{1} << k) - 1 < i) ++k;
    if ((std::uint64_t{1} << k) - 1 == i) return std::uint64_t{1} << (k - 1);
    i -= (std::uint64_t{1} << (k - 1)) - 1;
  }
}

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

void select_kernel(path_consistency& pc, std::optional<closure_kernel> kernel) {
  if (kernel && !pc.use_kernel(*kernel))
    throw error("allen::solve: this processor does not run the " +
                std::string(kernel_name(*kernel)) + " closure kernel");
}

// Membership of the split class as a flat table, for the selection scan.
const std::array<std::uint8_t, 8192>& membership(split_class c) {
  static const auto tables = [] {
    std::array<std::array<std::uint8_t, 8192>, 3> t{};
    for (unsigned r = 0; r < 8192; ++r)
      for (int k = 0; k < 3; ++k)
        t[k][r] =
            is_in(static_cast<split_class>(k), relation{static_cast<std::uint16_t>(r)}) ? 1 : 0;
    return t;
  }();
  return tables[static_cast<int>(c)];
}

// Restrictiveness of each basic relation: the total size of its compositions with every basic
// relation, both ways (van Beek & Manchak's idea; small = restrictive). A relation's weight is the
// sum over its members.
const std::array<std::uint16_t, 8192>& relation_weights() {
  static const auto table = [] {
    std::array<int, basic_count> per_basic{};
    for (int b = 0; b < basic_count; ++b)
      for (int c = 0; c < basic_count; ++c)
        per_basic[b] += compose(static_cast<basic>(b), static_cast<basic>(c)).size() +
                        compose(static_cast<basic>(c), static_cast<basic>(b)).size();
    std::array<std::uint16_t, 8192> t{};
    for (unsigned r = 0; r < 8192; ++r)
      for (int b = 0; b < basic_count; ++b)
        if ((r >> b) & 1u) t[r] = static_cast<std::uint16_t>(t[r] + per_basic[b]);
    return t;
  }();
  return table;
}

// A decision: first `piece` (stage 0), then the rest of the relation (stage 1), then done.
struct frame {
  edge e;
  relation piece;
  relation rest;
  int stage = 0;
  std::size_t mark = 0;
};

class search {
 public:
  search(network& net, const search_options& options, search_statistics& stats)
      : net_(net),
        options_(options),
        stats_(stats),
        member_(membership(options.split)),
        weight_(relation_weights()) {
    const auto n = static_cast<std::size_t>(net.size());
    conflicts_.assign(n * n, 1);
    select_kernel(pc_, options.kernel);
  }

  verdict run() {
    bool found = false;
    // Restarts (Luby's sequence times the base, in failed branches) keep the conflict counts, so
    // each run starts from the pairs that failed most; they are off when every leaf is visited.
    const bool restarts = options_.restart_base != 0 && !options_.visit_all_leaves;
    std::uint64_t luby_index = 1;
    std::uint64_t budget = restarts ? options_.restart_base * luby(luby_index) : 0;
    std::uint64_t failures = 0;
    const bool look_allowed = options_.lookahead > 0 && !options_.visit_all_leaves;
    look_on_ = look_allowed && options_.lookahead_after == 0;
    // What a node's outcome means for the loop; a dead end below the root counts as a backtrack.
    auto settle = [&](outcome o, bool root = false) -> std::optional<verdict> {
      switch (o) {
        case outcome::success:
          return verdict::consistent;
        case outcome::limit:
          return verdict::unknown;
        case outcome::counted:
          found = true;
          if (!root) ++stats_.backtracks;
          break;
        case outcome::failure:
          if (!root) ++stats_.backtracks;
          ++failures;
          break;
        case outcome::expanded:
          break;
      }
      return std::nullopt;
    };
    if (auto v = settle(enter(), true)) return *v;
    while (!stack_.empty()) {
      // A network that needed this many undone choices is hard: start again from the root, with
      // look-ahead from now on (the choices near the root are where it pays most).
      if (!look_on_ && look_allowed && stats_.backtracks >= options_.lookahead_after) {
        look_on_ = true;
        back_to_root();
        failures = 0;
        if (auto v = settle(enter(), true)) return *v;
        continue;
      }
      if (restarts && failures >= budget) {
        back_to_root();
        failures = 0;
        budget = options_.restart_base * luby(++luby_index);
        ++stats_.restarts;
        if (auto v = settle(enter(), true)) return *v;
        continue;
      }
      frame& f = stack_.back();
      undo(net_, trail_, f.mark);
      if (f.stage == 2) {
        stack_.pop_back();
        continue;
      }
      const edge e = f.e;
      const relation value = f.stage == 0 ? f.piece : f.rest;
      if (f.stage == 1) last_conflict_ = e;  // the first branch failed: revisit this pair first
      ++f.stage;
      assign(e, value);
      const auto r = pc_.run(net_, std::span<const edge>(&e, 1), &trail_);
      stats_.revisions += r.revisions;
      stats_.changes += r.changes;
      if (!r.consistent) {
        count_conflict(r, e);
        ++stats_.backtracks;
        ++failures;
        continue;
      }
      if (auto v = settle(enter())) return *v;
    }
    return found ? verdict::consistent : verdict::inconsistent;
  }

  // Fixes every remaining pair to a basic relation (the network is closed and all relations are
  // ORD-Horn, so closure decides each step).
  void instantiate() {
    const int n = net_.size();
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const relation r = net_.at(i, j);
        if (r.is_basic()) continue;
        bool done = false;
        for (basic b : r) {
          const std::size_t mark = trail_.size();
          const edge e{i, j};
          assign(e, b);
          const auto res = pc_.run(net_, std::span<const edge>(&e, 1), &trail_);
          stats_.revisions += res.revisions;
          if (res.consistent) {
            done = true;
            break;
          }
          undo(net_, trail_, mark);
        }
        if (!done)
          throw error(
              "allen::solve: no basic relation of a closed ORD-Horn pair is consistent (bug)");
      }
  }

 private:
  enum class outcome { success, failure, counted, limit, expanded };

  // Undoes every choice (the conflict counts stay).
  void back_to_root() {
    undo(net_, trail_, 0);
    stack_.clear();
    last_conflict_ = {};
  }

  // Conflict-directed weighting (dom/wdeg): the three pairs of the triangle whose composition
  // emptied a relation count one conflict more, so they get chosen earlier.
  void count_conflict(const closure_result& r, edge decided) {
    ++conflicts_[index(r.empty)];
    if (r.via >= 0) {
      ++conflicts_[index(edge{r.empty.from, r.via})];
      ++conflicts_[index(edge{r.empty.to, r.via})];
    } else {
      ++conflicts_[index(decided)];
    }
  }

  double key(int i, int j, std::uint16_t r) const {
    return static_cast<double>(weight_[r]) /
           static_cast<double>(conflicts_[static_cast<std::size_t>(i) * net_.size() + j]);
  }

  std::size_t index(edge e) const {
    const int lo = e.from < e.to ? e.from : e.to, hi = e.from < e.to ? e.to : e.from;
    return static_cast<std::size_t>(lo) * static_cast<std::size_t>(net_.size()) +
           static_cast<std::size_t>(hi);
  }

  void assign(edge e, relation r) {
    const auto idx = static_cast<std::uint32_t>(index(e));
    trail_.push_back({idx, net_.data()[idx]});
    net_.set(e.from, e.to, r);
  }

  // The network is closed; decide what to do with this node.
  outcome enter() {
    ++stats_.nodes;
    if (options_.node_limit != 0 && stats_.nodes > options_.node_limit) return outcome::limit;
    if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) return outcome::limit;
    if (options_.time_limit_seconds > 0 && seconds_since(start_) > options_.time_limit_seconds)
      return outcome::limit;
    for (;;) {
      const edge e = select();
      const bool leaf = e.from < 0;
      if (options_.node_check && !options_.node_check(net_, leaf)) return outcome::failure;
      if (leaf) {
        ++stats_.leaves;
        return options_.visit_all_leaves ? outcome::counted : outcome::success;
      }
      edge chosen = e;
      if (look_on_ && (options_.lookahead_depth == 0 || stack_.size() < options_.lookahead_depth)) {
        const auto look = look_ahead(e);
        if (look == look_result::dead) return outcome::failure;
        if (look == look_result::forced) continue;  // the network changed: choose again
        chosen = looked_;
      }
      const relation r = net_.at(chosen.from, chosen.to);
      const relation piece = choose_piece(r);
      stack_.push_back(frame{chosen, piece, r & ~piece, 0, trail_.size()});
      return outcome::expanded;
    }
  }

  enum class look_result { chosen, forced, dead };

  // Closes the network with pair e set to r and undoes it; the number of relations closure
  // refined, or -1 when it emptied one (the conflict is counted as in the search).
  std::int64_t probe(edge e, relation r) {
    const std::size_t mark = trail_.size();
    assign(e, r);
    const auto res = pc_.run(net_, std::span<const edge>(&e, 1), &trail_);
    stats_.revisions += res.revisions;
    stats_.changes += res.changes;
    ++stats_.probes;
    undo(net_, trail_, mark);
    if (!res.consistent) {
      count_conflict(res, e);
      return -1;
    }
    return static_cast<std::int64_t>(res.changes);
  }

  // Look-ahead over the `lookahead` best candidates (the first being `first`): both branches of
  // each are closed and undone. A candidate with a failing branch forces the other (kept, on the
  // trail of the current branch); with both failing the node is dead. Otherwise the candidate
  // whose branches refine most (the product of their counts) is chosen, in looked_.
  look_result look_ahead(edge first) {
    candidates(first);
    double best_score = -1;
    for (const edge c : candidates_) {
      const relation r = net_.at(c.from, c.to);
      const relation piece = choose_piece(r);
      const relation rest = r & ~piece;
      const std::int64_t a = probe(c, piece);
      const std::int64_t b = probe(c, rest);
      if (a < 0 && b < 0) return look_result::dead;
      if (a < 0 || b < 0) {
        assign(c, a < 0 ? rest : piece);
        const auto res = pc_.run(net_, std::span<const edge>(&c, 1), &trail_);
        stats_.revisions += res.revisions;
        stats_.changes += res.changes;
        ++stats_.forced;
        if (!res.consistent) return look_result::dead;  // cannot happen: the probe succeeded
        return look_result::forced;
      }
      const double score = static_cast<double>(a + 1) * static_cast<double>(b + 1);
      if (score > best_score) {
        best_score = score;
        looked_ = c;
      }
    }
    return look_result::chosen;
  }

  // The `lookahead` pairs outside the split class of smallest key (weight / conflicts, as in
  // select), `first` included first.
  void candidates(edge first) {
    candidates_.clear();
    candidates_.push_back(first);
    keyed_.clear();
    const int n = net_.size();
    const std::uint16_t* m = net_.data();
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const std::uint16_t r = m[i * n + j];
        if (member_[r] || (i == first.from && j == first.to) || (i == first.to && j == first.from))
          continue;
        keyed_.push_back({key(i, j, r), {i, j}});
      }
    const std::size_t want = std::min<std::size_t>(
        keyed_.size(),
        static_cast<std::size_t>(options_.lookahead > 1 ? options_.lookahead - 1 : 0));
    std::partial_sort(keyed_.begin(), keyed_.begin() + static_cast<std::ptrdiff_t>(want),
                      keyed_.end(), [](const auto& x, const auto& y) {
                        // ties in pair order, so that every standard library picks the same
                        if (x.first != y.first) return x.first < y.first;
                        return x.second.from != y.second.from ? x.second.from < y.second.from
                                                              : x.second.to < y.second.to;
                      });
    for (std::size_t k = 0; k < want; ++k) candidates_.push_back(keyed_[k].second);
  }

  // Value order: the piece of highest weight (least restrictive), then the larger, then the
  // smaller bit set.
  relation choose_piece(relation r) const {
    relation best;
    for (relation p : split(options_.split, r)) {
      if (best.is_empty() || weight_[p.bits()] > weight_[best.bits()] ||
          (weight_[p.bits()] == weight_[best.bits()] &&
           (p.size() > best.size() || (p.size() == best.size() && p.bits() < best.bits()))))
        best = p;
    }
    return best;
  }

  // Variable order: the pair of the last conflict if it still needs a decision; otherwise the pair
  // outside the split class with the smallest weight / conflict count (dom/wdeg), first in pair
  // order among equals.
  edge select() {
    const int n = net_.size();
    const std::uint16_t* m = net_.data();
    if (last_conflict_.from >= 0) {
      const edge e = last_conflict_;
      last_conflict_ = {};
      if (!member_[m[index(e)]]) return e;
    }
    edge best;
    double best_key = 0;
    for (int i = 0; i < n; ++i) {
      const std::uint16_t* row = m + i * n;
      for (int j = i + 1; j < n; ++j) {
        const std::uint16_t r = row[j];
        if (member_[r]) continue;
        const double k = key(i, j, r);
        if (best.from < 0 || k < best_key) {
          best = {i, j};
          best_key = k;
        }
      }
    }
    return best;
  }

  network& net_;
  const search_options& options_;
  search_statistics& stats_;
  const std::array<std::uint8_t, 8192>& member_;
  const std::array<std::uint16_t, 8192>& weight_;
  std::vector<std::uint32_t> conflicts_;  // per pair (i < j at i*n+j): 1 + conflicts seen
  edge last_conflict_;
  std::vector<frame> stack_;
  clock_type::time_point start_ = clock_type::now();
  bool look_on_ = false;
  std::vector<edge> candidates_;
  std::vector<std::pair<double, edge>> keyed_;
  edge looked_;
  std::vector<trail_entry> trail_;
  path_consistency pc_;
};

}  // namespace

solve_result solve(const network& input, const search_options& options) {
  solve_result out;
  network net = input;
  path_consistency pc;
  select_kernel(pc, options.kernel);
  const auto t0 = clock_type::now();
  out.root = pc.run(net);
  out.stats.closure_seconds = seconds_since(t0);
  out.stats.revisions = out.root.revisions;
  if (!out.root.consistent) {
    out.result = verdict::inconsistent;
    out.closed = input;
    out.stats.nodes = 1;
    return out;
  }
  out.closed = net;
  const auto t1 = clock_type::now();
  search s(net, options, out.stats);
  out.result = s.run();
  if (out.result == verdict::consistent && options.want_scenario && !options.visit_all_leaves) {
    s.instantiate();
    out.scenario = net;
  }
  out.stats.search_seconds = seconds_since(t1);
  return out;
}

solve_result close_only(const network& input, std::optional<closure_kernel> kernel) {
  solve_result out;
  network net = input;
  path_consistency pc;
  select_kernel(pc, kernel);
  const auto t0 = clock_type::now();
  out.root = pc.run(net);
  out.stats.closure_seconds = seconds_since(t0);
  out.stats.revisions = out.root.revisions;
  out.stats.nodes = 0;
  out.result = out.root.consistent ? verdict::consistent : verdict::inconsistent;
  out.closed = out.root.consistent ? net : input;
  return out;
}

std::string_view kernel_name(closure_kernel k) {
  switch (k) {
    case closure_kernel::portable:
      return "portable";
    case closure_kernel::avx2:
      return "avx2";
    case closure_kernel::avx512:
      return "avx512";
  }
  return "portable";
}

std::optional<closure_kernel> kernel_from_name(std::string_view name) {
  for (const auto k : {closure_kernel::portable, closure_kernel::avx2, closure_kernel::avx512})
    if (kernel_name(k) == name) return k;
  return std::nullopt;
}

}  // namespace maherp::compiler::allen
