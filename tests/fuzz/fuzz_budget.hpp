// The consistency budget of the fuzz targets that parse and check task files.
#pragma once

#include "maherp/compiler/check.hpp"

namespace maherp::fuzz {

// Small: the search's own correctness is fuzzed by fuzz_allen, and every input of the other
// targets would otherwise pay for a full search; an exhausted budget is W0314, not a hang.
// 16 nodes still reach the search's branching, pruning and give-up paths.
inline compiler::consistency_budget check_budget() {
  compiler::consistency_budget b;
  b.search_nodes = 16;
  b.hull_leaves = 4;
  return b;
}

}  // namespace maherp::fuzz
