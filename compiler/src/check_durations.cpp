// Pass: duration parameters and their discretisation to samples (language spec, section 4).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "context.hpp"
#include "maherp/compiler/durations.hpp"

namespace maherp::compiler::detail {

namespace {

std::string time_text(const ast::time& t) {
  return t.unit == ast::time_unit::none ? t.amount.text : t.amount.text + " " + ast::unit_name(t.unit);
}

std::string describe(const ast::duration& d) {
  std::string out;
  if (d.dist) {
    const auto& p = d.dist->params;
    switch (d.dist->kind) {
      case ast::distribution_kind::normal:
      case ast::distribution_kind::gamma:
      case ast::distribution_kind::lognormal:
        out = fmt::format("{}(mean: {}, sd: {})", ast::distribution_name(d.dist->kind), time_text(p[0]), time_text(p[1]));
        break;
      case ast::distribution_kind::geometric: out = fmt::format("geometric(mean: {})", time_text(p[0])); break;
      case ast::distribution_kind::uniform: out = fmt::format("uniform({}, {})", time_text(p[0]), time_text(p[1])); break;
      case ast::distribution_kind::exactly: out = fmt::format("exactly({})", time_text(p[0])); break;
    }
  }
  if (d.bounds) {
    out += fmt::format("{}within [{}, {}]", out.empty() ? "" : " ", time_text(d.bounds->low), time_text(d.bounds->high));
  }
  return out;
}

// Reads `within [lo, hi]` into samples; reports bounds that are negative or reversed.
std::optional<std::pair<long, long>> read_within(context& cx, const ast::within& w) {
  auto lo_s = seconds(cx, w.low, "a duration bound");
  auto hi_s = seconds(cx, w.high, "a duration bound");
  if (!lo_s || !hi_s) return std::nullopt;
  auto lo = std::optional<long>(std::llround(std::clamp(*lo_s / cx.m.dt, -1e15, 1e15)));
  auto hi = std::optional<long>(std::llround(std::clamp(*hi_s / cx.m.dt, -1e15, 1e15)));
  if (*lo_s < 0 || *hi_s < 0) {
    cx.error("E0252", w.where, "duration bounds cannot be negative");
    return std::nullopt;
  }
  if (*lo_s > *hi_s) {
    cx.error("E0252", w.where,
             fmt::format("the lower bound {} is above the upper bound {}; write 'within [{}, {}]'", time_text(w.low),
                         time_text(w.high), time_text(w.high), time_text(w.low)));
    return std::nullopt;
  }
  if (*hi < 1) {
    cx.error("E0252", w.where,
             fmt::format("the upper bound {} is less than one sample ({} s); durations last at least one sample",
                         time_text(w.high), cx.m.dt));
    return std::nullopt;
  }
  return std::pair<long, long>{std::max(1L, *lo), *hi};
}

void report_support(context& cx, const durations::discretised& dd, span where, const std::string& what) {
  using problem = durations::discretised::problem;
  switch (dd.error) {
    case problem::none:
      if (dd.max - dd.min + 1 > durations::warn_support) {
        cx.warning("W0255", where,
                   fmt::format("the duration of {} spans {} samples (more than {}): the filter's cost grows with it; "
                               "consider tighter 'within' bounds or a lower sampling rate",
                               what, dd.max - dd.min + 1, durations::warn_support));
      }
      return;
    case problem::support_too_large:
      cx.error("E0254", where,
               fmt::format("the duration of {} spans {} samples, more than the limit of {}; bound it with 'within "
                           "[lo, hi]' or lower the sampling rate",
                           what, dd.max - dd.min + 1, durations::max_support));
      return;
    case problem::no_mass:
      cx.error("E0253", where,
               fmt::format("the duration of {} has (almost) no probability inside its bounds (mass {:.3g} < 1e-9); "
                           "move the bounds towards the distribution's mean or change the distribution",
                           what, dd.mass));
      return;
    case problem::empty_support:
      cx.error("E0256", where,
               fmt::format("the duration of {} rounds to less than one sample at this sampling rate (dt = {} s)", what,
                           cx.m.dt));
      return;
  }
}

}  // namespace

// Discretises one duration clause; returns false when it was rejected (reported).
bool discretise_duration(context& cx, const ast::duration& d, const std::string& what, duration_model& out) {
  out.description = describe(d);
  out.where = d.where;
  out.specified = true;
  std::optional<std::pair<long, long>> within;
  if (d.bounds) {
    within = read_within(cx, *d.bounds);
    if (!within) return false;
  }
  if (!d.dist) {
    auto dd = durations::uniform_support(within->first, within->second);
    report_support(cx, dd, d.where, what);
    if (dd.error != durations::discretised::problem::none) return false;
    out.min = static_cast<int>(dd.min);
    out.max = static_cast<int>(dd.max);
    out.pmf = std::move(dd.pmf);
    return true;
  }
  const auto& dist = *d.dist;
  std::vector<double> v;
  for (const auto& p : dist.params) {
    auto s = seconds(cx, p, "a duration parameter");
    if (!s) return false;
    v.push_back(*s);
  }
  durations::distribution spec{dist.kind, v[0], v.size() > 1 ? v[1] : 0.0};
  const char* name = ast::distribution_name(dist.kind);
  bool ok = true;
  switch (dist.kind) {
    case ast::distribution_kind::normal:
    case ast::distribution_kind::gamma:
    case ast::distribution_kind::lognormal:
      if (!(v[0] > 0)) {
        cx.error("E0250", dist.params[0].where, fmt::format("the mean of {} must be positive", name));
        ok = false;
      }
      if (!(v[1] > 0)) {
        cx.error("E0250", dist.params[1].where, fmt::format("the sd of {} must be positive", name));
        ok = false;
      }
      break;
    case ast::distribution_kind::geometric:
      if (!(v[0] > 0)) {
        cx.error("E0250", dist.params[0].where, "the mean of geometric must be positive");
        ok = false;
      } else if (v[0] < cx.m.dt) {
        cx.error("E0250", dist.params[0].where,
                 fmt::format("the mean of geometric must be at least one sample ({} s)", cx.m.dt));
        ok = false;
      }
      break;
    case ast::distribution_kind::uniform:
      if (v[0] < 0) {
        cx.error("E0250", dist.params[0].where, "the low end of uniform cannot be negative");
        ok = false;
      } else if (!(v[0] < v[1])) {
        cx.error("E0251", dist.where,
                 fmt::format("uniform needs low < high, but {} >= {}", time_text(dist.params[0]),
                             time_text(dist.params[1])));
        ok = false;
      }
      break;
    case ast::distribution_kind::exactly:
      if (!(v[0] > 0)) {
        cx.error("E0250", dist.params[0].where, "exactly(t) needs a positive time");
        ok = false;
      }
      break;
  }
  if (!ok) return false;
  auto dd = durations::discretise(spec, cx.m.dt, within);
  report_support(cx, dd, d.where, what);
  if (dd.error != durations::discretised::problem::none) return false;
  out.min = static_cast<int>(dd.min);
  out.max = static_cast<int>(dd.max);
  out.pmf = std::move(dd.pmf);
  return true;
}

namespace {

// The default duration of a label without one: geometric(mean: 1 s) bounded to its 99.9 % quantile.
duration_model default_duration(const context& cx) {
  duration_model dm;
  durations::distribution g{ast::distribution_kind::geometric, std::max(1.0, cx.m.dt), 0};
  long hi = std::max(1L, static_cast<long>(std::llround(durations::quantile(g, 0.999, cx.m.dt) / cx.m.dt)));
  auto dd = durations::discretise(g, cx.m.dt, std::pair<long, long>{1, hi});
  dm.min = static_cast<int>(dd.min);
  dm.max = static_cast<int>(dd.max);
  dm.pmf = std::move(dd.pmf);
  dm.description = "geometric(mean: 1 s) (default)";
  return dm;
}

// The duration of one label line, given to each of its labels; false once the task's total
// support is over the limit (reported: the pass stops).
bool label_line_duration(context& cx, const ast::label_decl& d) {
  duration_model dm;
  if (d.duration) {
    std::string what = d.names.size() == 1 ? fmt::format("label '{}'", d.names[0].name)
                       : d.names.size() == 2
                           ? fmt::format("labels '{}', '{}'", d.names[0].name, d.names[1].name)
                           : fmt::format("labels '{}', '{}', ... ({} labels)", d.names[0].name, d.names[1].name,
                                         d.names.size());
    if (!discretise_duration(cx, *d.duration, what, dm)) return true;
  } else {
    dm = default_duration(cx);
    dm.where = d.where;
    std::vector<std::string> names;
    for (const auto& n : d.names) names.push_back(n.name);
    cx.warning("W0210", d.names[0].where,
               fmt::format("no duration for {} '{}': using geometric(mean: 1 s) up to its 99.9 % quantile; add "
                           "'duration ...' to say how long it lasts",
                           names.size() == 1 ? "label" : "labels", fmt::join(names, "', '")));
  }
  cx.support_samples += dm.pmf.size() * d.names.size();
  if (cx.support_samples > max_total_support) {
    cx.error("E0258", d.where,
             fmt::format("the durations of this task add up to more than {} samples of support; bound them "
                         "with 'within' or lower the sampling rate",
                         max_total_support));
    return false;
  }
  for (const auto& n : d.names) {
    auto it = cx.label_index.find(n.name);
    if (it != cx.label_index.end() && cx.m.labels[it->second].where == n.where) {
      cx.m.labels[it->second].duration = dm;
    }
  }
  return true;
}

// `duration within [lo, hi];` of a composite: its hull bounds, given once.
void composite_duration(context& cx, const ast::composite& c, composite_model& cm) {
  for (const auto& item : c.items) {
    const auto* cd = std::get_if<ast::composite_duration>(&item);
    if (!cd) continue;
    if (cd->value.dist) {
      cx.warning("W0259", cd->value.dist->where,
                 "a composite's duration is bounded, not distributed: only 'within [lo, hi]' is used; the "
                 "distribution is ignored");
    }
    if (!cd->value.bounds) continue;
    auto w = read_within(cx, *cd->value.bounds);
    if (!w) continue;
    if (cm.within) {
      auto& e = cx.error("E0257", cd->where, fmt::format("composite '{}' has two duration bounds; keep one", c.name.name));
      context::note(e, cm.within_where, "first given here");
    } else {
      cm.within = *w;
      cm.within_where = cd->where;
    }
  }
}

}  // namespace

void check_durations(context& cx) {
  if (!cx.have_dt) return;  // nothing can be discretised without dt (E0101/E0103 reported)
  for (const auto* l : items_of<ast::level>(cx.task)) {
    for (const auto& li : l->items) {
      if (const auto* d = std::get_if<ast::label_decl>(&li)) {
        if (!label_line_duration(cx, *d)) return;
      } else if (const auto* c = std::get_if<ast::composite>(&li)) {
        if (composite_model* cm = model_of(cx, *c)) composite_duration(cx, *c, *cm);
      }
    }
  }
}

}  // namespace maherp::compiler::detail
