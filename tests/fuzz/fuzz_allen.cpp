// libFuzzer target: arbitrary bytes as a plain CSP file. Nothing may crash; for every network read,
// every vector closure kernel and the portable one must agree revision for revision, the search's
// witness must be an atomic refinement of the input that closure leaves unchanged, and writing the
// network and reading it back must give the same network.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maherp/compiler/allen/closure.hpp"
#include "maherp/compiler/allen/csp.hpp"
#include "maherp/compiler/allen/solver.hpp"

namespace allen = maherp::compiler::allen;

// What one input may cost, so that the rate is steady and long runs are possible: work is counted
// in closure passes of n^3 over an n-node network. The three kernel runs cost 3; a search node
// up to 1 + 2 * lookahead (its own closure and both branches of each look-ahead candidate).
// Networks of more than max_nodes are skipped; a network is checked only when its kernel runs and
// one search node fit in what is left, and its search gets the nodes that still fit (at most 200).
// Deep searches on large networks are left to the unit tests and bench_allen.
constexpr int max_nodes = 40;
constexpr std::uint64_t input_budget = std::uint64_t{1} << 23;  // 131 passes over 40 nodes
constexpr std::uint64_t max_search_nodes = 200;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = allen::parse_csp(std::string_view(reinterpret_cast<const char*>(data), size));
  std::uint64_t left = input_budget;
  for (const auto& c : file.networks) {
    const allen::network& input = c.net;
    if (input.size() > max_nodes) continue;
    const std::uint64_t unit = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(input.size()) * input.size() * input.size());
    allen::search_options o;
    const std::uint64_t per_node = unit * (1 + 2 * static_cast<std::uint64_t>(o.lookahead));
    if (left < 3 * unit + per_node) continue;
    left -= 3 * unit;

    allen::network port = input;
    allen::path_consistency pp;
    pp.use_kernel(allen::closure_kernel::portable);
    const auto rp = pp.run(port);
    for (const auto kernel : {allen::closure_kernel::avx2, allen::closure_kernel::avx512}) {
      allen::path_consistency pv;
      if (!pv.use_kernel(kernel)) continue;
      allen::network vec = input;
      const auto rv = pv.run(vec);
      if (rv.consistent != rp.consistent || rv.revisions != rp.revisions ||
          rv.changes != rp.changes)
        __builtin_trap();
      if (rv.consistent ? !(vec == port) : (rv.empty != rp.empty || rv.via != rp.via))
        __builtin_trap();
    }
    const auto& rv = rp;

    o.node_limit = std::min(max_search_nodes, left / per_node);
    const auto r = allen::solve(input, o);
    left -= std::min(left, r.stats.nodes * per_node);
    if (r.result == allen::verdict::consistent) {
      if (!rv.consistent) __builtin_trap();
      const allen::network& s = r.scenario;
      if (s.size() != input.size()) __builtin_trap();
      for (int i = 0; i < s.size(); ++i)
        for (int j = 0; j < s.size(); ++j)
          if (!s.at(i, j).is_basic() || !input.at(i, j).includes(s.at(i, j))) __builtin_trap();
      allen::network again = s;
      if (!allen::close(again).consistent || !(again == s)) __builtin_trap();
    }
    if (r.result == allen::verdict::inconsistent && r.root.consistent != rv.consistent)
      __builtin_trap();

    const auto back = allen::parse_csp(allen::write_csp(input, c.name));
    if (!back.ok() || back.networks.size() != 1 || !(back.networks[0].net == input))
      __builtin_trap();
  }
  return 0;
}
