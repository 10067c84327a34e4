// PEGTL's grammar analysis finds no problems (no infinite loops, no left recursion).
#include <gtest/gtest.h>

#include <tao/pegtl/contrib/analyze.hpp>

#include "rules.hpp"

namespace tao::pegtl {
template <typename Name, typename R>
struct analyze_traits<Name, maherp::grammar::rules::guarded<R>> : analyze_traits<Name, typename seq<R>::rule_t> {};
// The rest of a comment may be empty and always succeeds, as `star<any>`.
template <typename Name, bool Block>
struct analyze_traits<Name, maherp::grammar::rules::comment_rest<Block>> : analyze_traits<Name, typename star<any>::rule_t> {};
// The last alternative of an item never matches and consumes nothing, as `raise` (which it replaces).
template <typename Name, typename E>
struct analyze_traits<Name, maherp::grammar::rules::unknown<E>> : analyze_traits<Name, typename raise<E>::rule_t> {};
}  // namespace tao::pegtl

TEST(grammar_analysis, finds_no_problems) {
  EXPECT_EQ(tao::pegtl::analyze<maherp::grammar::rules::file>(1), 0u);
}
