// Pass: the task header (its name, sampling, streams and observation channels).
#include <fmt/format.h>

#include <cmath>

#include "context.hpp"

namespace maherp::compiler::detail {

namespace {

// `sampling R;` exactly once, as a rate in Hz or a period in s or ms: sets dt.
void read_sampling(context& cx) {
  auto samplings = items_of<ast::sampling>(cx.task);
  if (samplings.empty()) {
    cx.error("E0101", cx.task.name.where,
             fmt::format("task '{}' has no sampling; add e.g. 'sampling 100 Hz;'", cx.task.name.name));
  }
  for (std::size_t i = 1; i < samplings.size(); ++i) {
    auto& d = cx.error("E0102", samplings[i]->where, "sampling is declared more than once; keep exactly one");
    context::note(d, samplings[0]->where, "first declared here");
  }
  if (samplings.empty()) return;
  const ast::time& r = samplings[0]->rate;
  double v = r.amount.value;
  if (r.unit == ast::time_unit::hertz) {
    if (!(v > 0) || !std::isfinite(v)) {
      cx.error("E0103", r.where, "the sampling rate must be a positive number of Hz, e.g. 'sampling 100 Hz;'");
    } else {
      cx.m.dt = 1.0 / v;
      cx.have_dt = true;
    }
  } else if (r.unit == ast::time_unit::samples) {
    cx.error("E0103", r.where, "the sampling must be a rate in Hz or a period in s or ms, not in samples");
  } else if (r.unit == ast::time_unit::none) {
    // The generic unit message would offer 'samples', which a sampling cannot use.
    cx.error("E0104", r.unit_word ? r.unit_word->where : r.where,
             fmt::format("{}: write the sampling as a rate, e.g. '{} Hz', or as a period, e.g. '{} ms'",
                         r.unit_word ? fmt::format("unknown unit '{}'", r.unit_word->name) : std::string("missing unit"),
                         r.amount.text, r.amount.text));
  } else if (auto s = seconds(cx, r, "the sampling period")) {
    if (!(*s > 0)) {
      cx.error("E0103", r.where, "the sampling period must be positive, e.g. 'sampling 10 ms;'");
    } else {
      cx.m.dt = *s;
      cx.have_dt = true;
    }
  }
}

// `streams a, b;` at most once; without it the task has one stream, `main`.
void read_streams(context& cx) {
  auto streams = items_of<ast::streams>(cx.task);
  for (std::size_t i = 1; i < streams.size(); ++i) {
    auto& d = cx.error("E0107", streams[i]->where,
                       "streams are declared more than once; list them all in one 'streams' declaration");
    context::note(d, streams[0]->where, "first declared here");
  }
  if (streams.empty()) {
    cx.m.streams.push_back({"main", cx.task.name.where, {}});
    cx.stream_index["main"] = 0;
    return;
  }
  for (const auto& id : streams[0]->names) {
    reserved_check(cx, id, "stream");
    auto [it, fresh] = cx.stream_index.try_emplace(id.name, static_cast<int>(cx.m.streams.size()));
    if (!fresh) {
      auto& d = cx.error("E0105", id.where, fmt::format("stream '{}' is listed twice", id.name));
      context::note(d, cx.m.streams[it->second].where, "first listed here");
      continue;
    }
    cx.m.streams.push_back({id.name, id.where, {}});
  }
}

// `observation x, y unit;` at most once, each channel named once.
void read_observation(context& cx) {
  auto observations = items_of<ast::observation>(cx.task);
  for (std::size_t i = 1; i < observations.size(); ++i) {
    auto& d = cx.error("E0106", observations[i]->where, "observation is declared more than once; keep one");
    context::note(d, observations[0]->where, "first declared here");
  }
  if (observations.empty()) return;
  std::map<std::string, span, std::less<>> seen;
  for (const auto& id : observations[0]->channels) {
    reserved_check(cx, id, "channel");
    auto [it, fresh] = seen.try_emplace(id.name, id.where);
    if (!fresh) {
      auto& d = cx.error("E0109", id.where, fmt::format("channel '{}' is listed twice", id.name));
      context::note(d, it->second, "first listed here");
      continue;
    }
    cx.m.channels.push_back(id.name);
  }
  if (observations[0]->unit) cx.m.channel_unit = observations[0]->unit->name;
}

}  // namespace

void check_header(context& cx) {
  cx.m.task = cx.task.name.name;
  cx.m.task_where = cx.task.name.where;
  reserved_check(cx, cx.task.name, "task");
  read_sampling(cx);
  read_streams(cx);
  read_observation(cx);
}

}  // namespace maherp::compiler::detail
