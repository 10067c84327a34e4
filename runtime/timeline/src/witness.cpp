// Witness charts of a composite: slot lanes, guide lines at every endpoint, relation texts.
#include "maherp/timeline/witness.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "canvas.hpp"
#include "maherp/timeline/palette.hpp"
#include "maherp/timeline/ticks.hpp"

namespace maherp::timeline {
namespace {

struct witness_style {
  double ui = 1;
  detail::font text, small, title;
  int pad = 0, lane_h = 0, gap_h = 0, tick_len = 0, axis_h = 0;
};

witness_style make_style(int width) {
  witness_style s;
  // Witness charts are narrower than timelines: size the text for a 1000 px chart.
  s.ui = detail::ui_scale(width * 1600 / 1000);
  const double ui = s.ui;
  std::tie(s.text, s.small, s.title) = detail::chart_fonts(ui);
  s.pad = detail::scaled(8, ui);
  s.lane_h = detail::scaled(26, ui);
  s.gap_h = detail::line_height(s.small) + s.pad;
  s.tick_len = detail::scaled(5, ui);
  s.axis_h = s.tick_len + detail::line_height(s.text) + detail::scaled(8, ui);
  return s;
}

std::string slot_name(const witness_slot& s) {
  return fmt::format("{}: {}", s.name, s.label);
}

std::string relation_text(const witness_scenario& w, std::size_t i) {
  return fmt::format("{} {} {}", w.slots[i].name, w.relations[i], w.slots[i + 1].name);
}

struct witness_plan {
  witness_layout layout;
  witness_style st;
  int title_h = 0;
  int name_x = 0, name_w = 0;
};

result<witness_plan> make_plan(const witness_scenario& w, const witness_options& opt) {
  using R = result<witness_plan>;
  if (opt.width < min_image_width || opt.width > max_image_side) {
    return R::fail(
        fmt::format("width {} is outside [{}, {}]", opt.width, min_image_width, max_image_side));
  }
  if (w.slots.empty()) return R::fail("the witness scenario has no slots");
  if (!w.relations.empty() && w.relations.size() + 1 != w.slots.size()) {
    return R::fail(fmt::format("{} relations for {} slots: expected {} (between consecutive slots)",
                               w.relations.size(), w.slots.size(), w.slots.size() - 1));
  }
  std::int64_t lo = w.slots[0].start, hi = w.slots[0].end;
  for (const auto& s : w.slots) {
    if (s.end <= s.start) {
      return R::fail(fmt::format("slot '{}' has end {} <= start {}", s.name, s.end, s.start));
    }
    lo = std::min(lo, s.start);
    hi = std::max(hi, s.end);
  }
  witness_plan p;
  p.st = make_style(opt.width);
  const auto& st = p.st;
  witness_layout& L = p.layout;
  L.width = opt.width;

  int name_w = 0;
  for (const auto& s : w.slots)
    name_w = std::max(name_w, detail::text_size(slot_name(s), st.text).width);
  name_w = std::min(name_w, opt.width / 3);
  p.name_x = st.pad;
  p.name_w = name_w;
  const int left = p.name_x + name_w + 2 * st.pad;
  const int right = detail::scaled(30, st.ui);
  const int plot_w = opt.width - left - right;
  if (plot_w < 100)
    return R::fail("the chart is too narrow for its slot names: use a larger width");

  const double span = static_cast<double>(hi - lo);
  const double margin = std::max(1.0, std::ceil(span * 0.04));
  L.t0 =
      lo >= 0 ? std::max(0.0, static_cast<double>(lo) - margin) : static_cast<double>(lo) - margin;
  L.t1 = static_cast<double>(hi) + margin;

  p.title_h = detail::line_height(st.title) + 2 * st.pad;
  const double lanes_h = static_cast<double>(w.slots.size()) * st.lane_h +
                         static_cast<double>(w.slots.size() - 1) * st.gap_h;
  const double height = p.title_h + st.pad + lanes_h + st.pad + st.axis_h + st.pad;
  if (std::string e = detail::check_size(opt.width, height); !e.empty()) return R::fail(e);
  L.height = static_cast<int>(height);

  int y = p.title_h + st.pad;
  const int plot_top = y;
  for (std::size_t i = 0; i < w.slots.size(); ++i) {
    L.lanes.push_back({left, y, plot_w, st.lane_h});
    y += st.lane_h;
    if (i + 1 < w.slots.size()) {
      if (!w.relations.empty()) L.relations.push_back({left, y, plot_w, st.gap_h});
      y += st.gap_h;
    }
  }
  y += st.pad;
  L.axis_y = y;
  L.plot = {left, plot_top, plot_w, y - plot_top};

  // Ticks: in seconds when dt is known, else in samples (integers: steps of at least 1).
  const bool seconds = w.dt > 0 && std::isfinite(w.dt);
  const double unit = seconds ? w.dt : 1.0;
  const double px_per_unit = plot_w / ((L.t1 - L.t0) * unit);
  double step = nice_step(detail::scaled(80, st.ui) / px_per_unit);
  if (!seconds) step = std::max(step, 1.0);
  for (double v : ticks_between(L.t0 * unit, L.t1 * unit, step)) {
    const double sample = v / unit;
    L.ticks.push_back({sample, L.column_of(sample), tick_text(v, step)});
  }
  return R::ok(std::move(p));
}

}  // namespace

double witness_layout::x_of(double sample) const {
  return plot.x + (sample - t0) * plot.width / (t1 - t0);
}

int witness_layout::column_of(double sample) const {
  return detail::to_px(std::floor(x_of(sample)));
}

result<witness_layout> compute_witness_layout(const witness_scenario& scenario,
                                              const witness_options& options) {
  auto p = make_plan(scenario, options);
  if (!p) return result<witness_layout>::fail(p);
  return result<witness_layout>::ok(std::move(p.value->layout));
}

result<std::string> render_witness(const witness_scenario& w, const witness_options& options) {
  auto planned = make_plan(w, options);
  if (!planned) return result<std::string>::fail(planned);
  const witness_plan& p = *planned;
  const witness_layout& L = p.layout;
  const auto& st = p.st;
  cv::Mat img(L.height, L.width, CV_8UC3, detail::bgr(background));

  const int text_h = detail::text_size("Ag", st.text).height;
  const int small_h = detail::text_size("Ag", st.small).height;
  std::string title =
      w.title.empty() ? fmt::format("composite {}: witness scenario", w.composite) : w.title;
  detail::draw_text(img, detail::fit_text(title, st.title, L.width - 2 * st.pad), st.pad,
                    st.pad + detail::text_size("Ag", st.title).height, st.title, text_colour);
  if (w.dt > 0) {
    std::string unit = fmt::format("dt {:g} s", w.dt);
    int uw = detail::text_size(unit, st.small).width;
    int tw = detail::text_size(title, st.title).width;
    if (st.pad + tw + 3 * st.pad + uw < L.width - st.pad) {
      detail::draw_text(img, unit, L.width - st.pad - uw,
                        st.pad + detail::text_size("Ag", st.title).height, st.small,
                        muted_text_colour);
    }
  }

  std::unordered_map<std::string, std::size_t> label_index;
  for (const auto& s : w.slots) label_index.emplace(s.label, label_index.size());

  for (const rect& lane : L.lanes) detail::fill(img, lane, lane_background);
  // Guide lines at every endpoint, through all lanes: equal endpoints line up visibly.
  const rgb guide{200, 200, 200};
  for (const auto& s : w.slots) {
    for (double e : {static_cast<double>(s.start), static_cast<double>(s.end)}) {
      const int x = std::clamp(detail::to_px(L.x_of(e)), L.plot.x, L.plot.right() - 1);
      for (int y = L.plot.y; y < L.axis_y; y += 4)
        detail::vline(img, x, y, std::min(y + 2, L.axis_y), guide);
    }
  }

  for (std::size_t i = 0; i < w.slots.size(); ++i) {
    const auto& s = w.slots[i];
    const rect& lane = L.lanes[i];
    const int c0 = detail::to_px(L.x_of(static_cast<double>(s.start)));
    const int c1 = std::max(c0 + 1, detail::to_px(L.x_of(static_cast<double>(s.end))));
    const rgb colour = label_colour(label_index[s.label]);
    rect box{c0, lane.y, c1 - c0, lane.height};
    detail::fill(img, box, colour);
    std::string range = fmt::format("[{}, {})", s.start, s.end);
    if (!detail::draw_text_in(img, fmt::format("{} {}", s.label, range), box, st.small,
                              text_on(colour), st.pad / 2)) {
      detail::draw_text_in(img, range, box, st.small, text_on(colour), st.pad / 2);
    }
    detail::draw_text(img, detail::fit_text(slot_name(s), st.text, p.name_w), p.name_x,
                      lane.y + (lane.height + text_h) / 2, st.text, text_colour);
  }

  for (std::size_t i = 0; i < L.relations.size(); ++i) {
    const rect& box = L.relations[i];
    const auto& a = w.slots[i];
    const auto& b = w.slots[i + 1];
    // Anchor between the end of the upper slot and the start of the lower one: the meeting point
    // for "meets", the middle of the gap for "before", inside both for overlaps.
    const double anchor = L.x_of((static_cast<double>(a.end) + static_cast<double>(b.start)) / 2);
    std::string text = detail::fit_text(relation_text(w, i), st.small, box.width);
    const int tw = detail::text_size(text, st.small).width;
    const int x = std::clamp(detail::to_px(anchor) - tw / 2, box.x, box.right() - tw);
    const int baseline = box.y + (box.height + small_h) / 2;
    detail::fill(img, {x - 3, box.y + 1, tw + 6, box.height - 2}, background);
    detail::draw_text(img, text, x, baseline, st.small, text_colour);
  }

  detail::hline(img, L.plot.x, L.plot.right(), L.axis_y, axis_colour);
  for (const auto& tk : L.ticks) {
    detail::vline(img, tk.position, L.axis_y, L.axis_y + st.tick_len, axis_colour);
    const int tw = detail::text_size(tk.text, st.text).width;
    detail::draw_text(img, tk.text, std::clamp(tk.position - tw / 2, 0, L.width - tw - 1),
                      L.axis_y + st.tick_len + st.pad / 2 + text_h, st.text, text_colour);
  }
  detail::draw_text(img, w.dt > 0 ? "t [s]" : "sample", p.name_x,
                    L.axis_y + st.tick_len + st.pad / 2 + text_h, st.text, muted_text_colour);
  return detail::encode_png(img);
}

}  // namespace maherp::timeline
