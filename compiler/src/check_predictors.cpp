// Pass: predictors (motion forecasters of level-0 labels, classifiers of one level) and their model files.
#include <fmt/format.h>

#include <filesystem>

#include "context.hpp"

namespace maherp::compiler::detail {

namespace {

// The labels a predictor is `for`; false when one is unknown or of the wrong level (reported).
bool read_predictor_labels(context& cx, const ast::predictor& p, predictor_model& pm) {
  bool ok = true;
  int level = -1;
  for (const auto& id : p.labels) {
    auto it = cx.label_index.find(id.name);
    if (it == cx.label_index.end()) {
      cx.error("E0601", id.where, fmt::format("unknown label '{}'{}", id.name, suggestion(id.name, label_names(cx))));
      ok = false;
      continue;
    }
    const auto& lab = cx.m.labels[it->second];
    if (p.kind == ast::predictor_kind::motion && lab.level != 0) {
      cx.error("E0602", id.where,
               fmt::format("a motion predictor forecasts movements of level 0, but '{}' is on level {}; use a "
                           "classifier for composites",
                           id.name, lab.level));
      ok = false;
    }
    if (p.kind == ast::predictor_kind::classifier) {
      if (level >= 0 && lab.level != level) {
        cx.error("E0603", id.where,
                 fmt::format("the labels of one classifier belong to one level, but '{}' is on level {} and '{}' on "
                             "level {}",
                             id.name, lab.level, cx.m.labels[pm.labels.front()].name, level));
        ok = false;
      }
      if (level < 0) level = lab.level;
    }
    pm.labels.push_back(it->second);
  }
  return ok;
}

// `window N` / `horizon N`: a positive whole number of samples; false when it is not (reported).
bool read_samples(context& cx, const std::optional<ast::number>& n, const char* what, int& out) {
  if (!n) return true;
  if (!n->is_integer() || !(n->value >= 1) || n->value > 1e9) {
    cx.error("E0604", n->where, fmt::format("{} must be a positive whole number of samples, not '{}'", what, n->text));
    return false;
  }
  out = static_cast<int>(n->value);
  return true;
}

}  // namespace

void check_predictors(context& cx) {
  for (const auto* ps : items_of<ast::predictors>(cx.task)) {
    for (const auto& p : ps->items) {
      predictor_model pm;
      pm.kind = p.kind;
      pm.path = p.path;
      pm.where = p.where;
      std::filesystem::path path(p.path);
      pm.resolved_path = (path.is_absolute() ? path : cx.opts.task_dir / path).lexically_normal().string();
      bool ok = read_predictor_labels(cx, p, pm);
      ok = read_samples(cx, p.window, "the window", pm.window) && ok;
      ok = read_samples(cx, p.horizon, "the horizon", pm.horizon) && ok;
      std::error_code ec;
      if (!std::filesystem::exists(pm.resolved_path, ec)) {
        cx.warning("W0605", p.path_where,
                   fmt::format("model file '{}' does not exist (looked for '{}'); the runtime will fail to load it",
                               p.path, pm.resolved_path));
      }
      if (ok) cx.m.predictors.push_back(std::move(pm));
    }
  }
}

}  // namespace maherp::compiler::detail
