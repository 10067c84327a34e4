// Shared state of the checker's passes over one task, and the look-ups several passes make.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "maherp/compiler/check.hpp"
#include "maherp/compiler/model.hpp"

namespace maherp::compiler::detail {

namespace ast = grammar::ast;

struct context {
  const ast::task& task;
  const grammar::source_file& src;
  grammar::diagnostic_sink& sink;
  const check_options& opts;
  // Errors in the sink before this task: several files may share a sink, and each file's passes
  // gate on its own errors only.
  std::size_t errors_before = 0;
  model m{};

  // Names of labels and composites (index into m.labels), streams, relation sets.
  std::map<std::string, int, std::less<>> label_index{};
  std::map<std::string, int, std::less<>> stream_index{};
  struct set_entry {
    const ast::relation_set* decl;
    std::optional<relation> value;
    bool resolving = false;
  };
  std::map<std::string, set_entry, std::less<>> relation_sets{};
  bool have_dt = false;
  bool too_large = false;  // a size limit was exceeded: passes with dense tables are skipped
  std::size_t support_samples = 0;  // durations discretised so far, against max_total_support

  bool has_errors() const { return sink.errors() > errors_before; }
  grammar::diagnostic& error(const char* code, span where, std::string message) {
    return sink.error(code, where, std::move(message));
  }
  grammar::diagnostic& warning(const char* code, span where, std::string message) {
    return sink.warning(code, where, std::move(message));
  }
  static void note(grammar::diagnostic& d, span where, std::string message) {
    d.notes.push_back({std::move(message), where, true});
  }
  static void hint(grammar::diagnostic& d, std::string message) { d.notes.push_back({std::move(message), {}, false}); }
};

bool is_reserved(std::string_view name);
// "did you mean 'x'?" when a candidate is close to `name` (edit distance), else empty.
std::string suggestion(std::string_view name, const std::vector<std::string>& candidates);
// Reports E0108 when `id` is a reserved word used to name a `what`.
void reserved_check(context& cx, const ast::ident& id, const char* what);

// The task's top-level declarations of one kind, in source order.
template <typename T>
std::vector<const T*> items_of(const ast::task& t) {
  std::vector<const T*> out;
  for (const auto& it : t.items)
    if (auto* p = std::get_if<T>(&it)) out.push_back(p);
  return out;
}

// Names for "did you mean" and "declared ..." lists.
std::vector<std::string> stream_names(const context& cx);
std::vector<std::string> label_names(const context& cx);  // labels and composites, every level
std::vector<std::string> label_names_of_level(const context& cx, int level);

// The stream a declaration names: its index, or -1 after reporting `code` ("unknown stream").
int find_stream(context& cx, const ast::ident& name, const char* code);

// The model of the composite this AST node declares; absent when its declaration was rejected
// (a duplicate name, or a composite on level 0).
composite_model* model_of(context& cx, const ast::composite& c);

// Resolves a relation union written by the author; reports unknown names. nullopt on error.
std::optional<relation> resolve_relations(context& cx, const ast::relations& r);
// Converts a time to seconds using dt for `samples`; reports a missing or wrong unit.
std::optional<double> seconds(context& cx, const ast::time& t, const char* what);

// Size limits: tables are dense in labels, so a task beyond these is rejected with an error
// instead of exhausting memory.
inline constexpr std::size_t max_labels = 10000;
inline constexpr std::size_t max_labels_per_stream = 2000;
inline constexpr std::size_t max_slots = 200;
inline constexpr std::size_t max_total_support = 20'000'000;

// The passes, in the order check() runs them; each lives in the file named after it.
void check_header(context& cx);
void check_relation_sets(context& cx);
void check_levels(context& cx);
void check_durations(context& cx);
void check_composites(context& cx);
void check_limits(context& cx);
void check_rules(context& cx);
void check_transitions(context& cx);
void check_predictors(context& cx);
// The composite consistency pass (Allen closure, complete search, metric durations).
void check_consistency(context& cx);

}  // namespace maherp::compiler::detail
