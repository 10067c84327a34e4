// The checker's driver: runs the passes over one task in order, and the front end in one call.
#include "maherp/compiler/check.hpp"

#include "context.hpp"
#include "maherp/grammar/parser.hpp"

namespace maherp::compiler {

using namespace detail;

model check(const grammar::ast::task& task, const grammar::source_file& src, grammar::diagnostic_sink& sink,
            const check_options& opts) {
  // The sink may already hold other files' errors (check of several files): count this file's.
  context cx{.task = task, .src = src, .sink = sink, .opts = opts, .errors_before = sink.errors()};
  check_header(cx);
  check_relation_sets(cx);
  check_levels(cx);
  check_durations(cx);
  check_composites(cx);
  check_limits(cx);
  check_rules(cx);
  if (!cx.too_large) check_transitions(cx);
  check_predictors(cx);
  if (opts.consistency && !cx.has_errors() && !cx.too_large) check_consistency(cx);
  return std::move(cx.m);
}

front_end_result parse_and_check(const grammar::source_file& src, grammar::diagnostic_sink& sink,
                                 const check_options& opts) {
  front_end_result r;
  const std::size_t errors_before = sink.errors();
  r.tree = grammar::parse(src, sink);
  // Semantic checks on a tree with syntax errors would report cascades of bogus errors.
  if (r.tree.root && sink.errors() == errors_before) r.checked = check(*r.tree.root, src, sink, opts);
  return r;
}

}  // namespace maherp::compiler
