// libFuzzer target: arbitrary bytes as a plain CSP file. Nothing may crash; for every network read,
// every vector closure kernel and the portable one must agree revision for revision, the search's
// witness must be an atomic refinement of the input that closure leaves unchanged, and writing the
// network and reading it back must give the same network.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maherp/compiler/allen/closure.hpp"
#include "maherp/compiler/allen/csp.hpp"
#include "maherp/compiler/allen/solver.hpp"

namespace allen = maherp::compiler::allen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = allen::parse_csp(std::string_view(reinterpret_cast<const char*>(data), size));
  for (const auto& c : file.networks) {
    const allen::network& input = c.net;
    if (input.size() > 80) continue;  // keep each input fast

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

    allen::search_options o;
    o.node_limit = 200;
    const auto r = allen::solve(input, o);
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
