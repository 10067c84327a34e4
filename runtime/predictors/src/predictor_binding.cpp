// Loading and checking the predictor files bound by a task against its tables.
#include "maherp/runtime/predictor_binding.hpp"

namespace maherp::runtime {

namespace {

std::string list_text(const std::vector<std::string>& v) {
  std::string r;
  for (const auto& s : v) r += (r.empty() ? "" : ", ") + s;
  return r;
}

// Checks what a bound predictor shares with the tables and builds its bindings; a sentence
// naming the file otherwise.
std::optional<std::string> check(const tables& t, const predictor_table& p, const predictor_info& info,
                                 std::vector<evidence_binding>& bindings) {
  const std::string& path = p.path;
  std::vector<std::string> channels;
  for (const auto& c : t.channels) channels.push_back(c.name);
  if (!channels.empty() && info.channels != channels)
    return path + ": the model reads channels (" + list_text(info.channels) + ") but the task observes (" +
           list_text(channels) + ")";
  if (p.window != 0 && p.window != info.window)
    return path + ": the task binds it with a window of " + std::to_string(p.window) + " samples but the model's W is " +
           std::to_string(info.window);
  if (p.kind == predictor_kind::motion && p.horizon != 0 && p.horizon != info.horizon)
    return path + ": the task binds it with a horizon of " + std::to_string(p.horizon) + " samples but the model's P is " +
           std::to_string(info.horizon);
  for (int l : p.labels) {
    if (l < 0 || std::size_t(l) >= t.labels.size()) return path + ": bound to a label index outside the tables";
    const std::string& name = t.labels[std::size_t(l)].name;
    const int m = info.label_index(name);
    if (m < 0) return path + ": the model has no label '" + name + "' (it knows " + list_text(info.labels) + ")";
    bindings.push_back({l, m});
  }
  return std::nullopt;
}

}  // namespace

result<bound_predictors> load_bound_predictors(const tables& t) {
  bound_predictors out;
  for (const auto& p : t.predictors) {
    if (p.kind == predictor_kind::motion) {
      auto f = load_forecaster(p.path);
      if (!f) return result<bound_predictors>::fail(f);
      bound_forecaster b{p.path, std::move(*f.value), {}};
      if (auto e = check(t, p, b.model->info(), b.bindings))
        return result<bound_predictors>::fail(*e);
      out.forecasters.push_back(std::move(b));
    } else {
      auto c = load_classifier(p.path);
      if (!c) return result<bound_predictors>::fail(c);
      bound_classifier b{p.path, std::move(*c.value), {}};
      if (auto e = check(t, p, b.model->info(), b.bindings))
        return result<bound_predictors>::fail(*e);
      out.classifiers.push_back(std::move(b));
    }
  }
  result<bound_predictors> r;
  r.value = std::move(out);
  return r;
}

}  // namespace maherp::runtime
