// Pass: relation sets (`relation NAME = r1 | r2;`), each declared once and resolved to a union.
#include <fmt/format.h>

#include "context.hpp"

namespace maherp::compiler::detail {

void check_relation_sets(context& cx) {
  for (const auto* rs : items_of<ast::relation_set>(cx.task)) {
    reserved_check(cx, rs->name, "relation set");
    auto [it, fresh] = cx.relation_sets.try_emplace(rs->name.name, context::set_entry{.decl = rs, .value = std::nullopt});
    if (!fresh) {
      auto& d = cx.error("E0310", rs->name.where, fmt::format("relation set '{}' is declared twice", rs->name.name));
      context::note(d, it->second.decl->name.where, "first declared here");
    }
  }
  for (auto& [name, e] : cx.relation_sets) {
    if (!e.value) {
      e.resolving = true;
      e.value = resolve_relations(cx, e.decl->value);
      e.resolving = false;
      if (!e.value) e.value = relation::universal();
    }
  }
}

}  // namespace maherp::compiler::detail
