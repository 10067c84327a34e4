// Timeline charts: layout of rows, lanes and strips, then drawing with OpenCV.
#include "maherp/timeline/timeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <set>
#include <unordered_map>

#include "canvas.hpp"
#include "maherp/timeline/palette.hpp"
#include "maherp/timeline/ticks.hpp"

namespace maherp::timeline {
namespace {

using runtime::interval;
using runtime::intervals_file;

// Sizes in pixels for a chart of a given width (all scale together).
struct style {
  double ui = 1;
  detail::font text, small, title;
  int pad = 0;
  int sub_lane_h = 0, sub_lane_gap = 0, mismatch_gap = 0, mismatch_h = 0;
  int lane_gap = 0, level_gap = 0, belief_h = 0;
  int tick_len = 0, axis_h = 0, row_gap = 0;
  int swatch = 0;
};

style make_style(int width) {
  style s;
  s.ui = detail::ui_scale(width);
  const double ui = s.ui;
  std::tie(s.text, s.small, s.title) = detail::chart_fonts(ui, 0.62);
  s.pad = detail::scaled(8, ui);
  s.sub_lane_h = detail::scaled(22, ui);
  s.sub_lane_gap = detail::scaled(2, ui);
  s.mismatch_gap = detail::scaled(2, ui);
  s.mismatch_h = detail::scaled(5, ui);
  s.lane_gap = detail::scaled(6, ui);
  s.level_gap = detail::scaled(8, ui);
  s.belief_h = detail::scaled(44, ui);
  s.tick_len = detail::scaled(5, ui);
  s.axis_h = s.tick_len + detail::line_height(s.text) + detail::scaled(6, ui);
  s.row_gap = detail::scaled(16, ui);
  s.swatch = detail::scaled(12, ui);
  return s;
}

struct lane_key {
  int level;
  std::optional<std::string> stream;
};

// Highest level first; within a level the stream-less lane first, then streams by name.
bool lane_before(const lane_key& a, const lane_key& b) {
  if (a.level != b.level) return a.level > b.level;
  if (a.stream.has_value() != b.stream.has_value()) return !a.stream.has_value();
  return a.stream.value_or("") < b.stream.value_or("");
}

std::string lane_name(const lane_key& k) {
  return k.stream ? fmt::format("L{} {}", k.level, *k.stream) : fmt::format("L{}", k.level);
}

std::string belief_name(const runtime::beliefs& b) {
  if (b.level) return fmt::format("belief level {}", *b.level);
  return b.stream ? fmt::format("belief {}", *b.stream) : std::string("belief");
}

// Row durations that automatic wrapping chooses from (seconds).
constexpr std::array<double, 12> nice_row_durations = {1,  2,  5,   10,  15,  20,
                                                       30, 60, 120, 300, 600, 900};

// Everything the layout decides that drawing needs beyond the public layout.
struct plan {
  chart_layout layout;
  style st;
  std::vector<lane_key> lanes;
  std::vector<std::size_t> belief_sets;  // drawn belief sets, in file order
  std::unordered_map<std::string, std::size_t> label_index;
  std::string title, subtitle;
  int name_col_x = 0, name_col_w = 0, track_col_x = 0, track_col_w = 0;
  bool any_low_confidence = false;
};

struct legend_item {
  std::string text;
  rgb colour;
  bool bar = false;  // a thin bar (mismatch) instead of a square swatch
  int x = 0, y = 0;  // top-left of the swatch
};

// Flow layout of the legend over the full width; returns the height used.
int place_legend(std::vector<legend_item>& items, const style& st, int width, int top) {
  if (items.empty()) return 0;
  const int line = std::max(st.swatch, detail::line_height(st.text)) + st.pad / 2;
  int x = st.pad, y = top;
  for (auto& item : items) {
    // A name longer than the whole line is shortened rather than run off the image.
    item.text = detail::fit_text(item.text, st.text, width - 3 * st.pad - st.swatch);
    int w = st.swatch + st.pad / 2 + detail::text_size(item.text, st.text).width;
    if (x > st.pad && x + w > width - st.pad) {
      x = st.pad;
      y += line;
    }
    item.x = x;
    item.y = y;
    x += w + st.pad * 2;
  }
  return y + line - top + st.pad / 2;
}

std::vector<legend_item> legend_items(const plan& p, const intervals_file& file) {
  std::vector<legend_item> items;
  for (std::size_t i = 0; i < p.layout.labels.size(); ++i) {
    items.push_back({p.layout.labels[i], label_colour(i)});
  }
  if (p.layout.tracks.size() >= 2) {
    items.push_back({fmt::format("mismatch vs {}", file.tracks[p.layout.tracks[0]].name),
                     mismatch_colour, true});
  }
  if (p.any_low_confidence)
    items.push_back({"paler = lower confidence",
                     blend(label_colour(0), lane_background, confidence_alpha(0.3))});
  return items;
}

result<plan> make_plan(const intervals_file& file, const render_options& opt) {
  using R = result<plan>;
  if (opt.width < min_image_width || opt.width > max_image_side) {
    return R::fail(
        fmt::format("width {} is outside [{}, {}]", opt.width, min_image_width, max_image_side));
  }
  if (!(file.dt > 0) || !std::isfinite(file.dt)) {
    return R::fail(fmt::format("dt must be a positive number of seconds, not {}", file.dt));
  }
  plan p;
  chart_layout& L = p.layout;
  p.st = make_style(opt.width);
  const style& st = p.st;
  L.width = opt.width;
  L.dt = file.dt;

  // Tracks to draw.
  if (opt.tracks.empty()) {
    for (std::size_t t = 0; t < file.tracks.size(); ++t) L.tracks.push_back(t);
  } else {
    for (const auto& name : opt.tracks) {
      auto it = std::find_if(file.tracks.begin(), file.tracks.end(),
                             [&](const runtime::track& t) { return t.name == name; });
      if (it == file.tracks.end()) return R::fail(fmt::format("no track named '{}'", name));
      std::size_t idx = static_cast<std::size_t>(it - file.tracks.begin());
      if (std::find(L.tracks.begin(), L.tracks.end(), idx) != L.tracks.end()) {
        return R::fail(fmt::format("track '{}' is asked for twice", name));
      }
      L.tracks.push_back(idx);
    }
  }
  if (opt.beliefs) {
    for (std::size_t b = 0; b < file.belief_sets.size(); ++b) {
      const auto& name = file.belief_sets[b].track;
      bool drawn = std::any_of(L.tracks.begin(), L.tracks.end(),
                               [&](std::size_t t) { return file.tracks[t].name == name; });
      // Beliefs of a track that is not in the file at all are still drawn when all tracks are.
      if (drawn || (opt.tracks.empty() && file.tracks.empty())) p.belief_sets.push_back(b);
    }
  }

  L.labels = runtime::label_order(file);
  for (std::size_t i = 0; i < L.labels.size(); ++i) p.label_index.emplace(L.labels[i], i);

  // Lanes and the end of the data.
  std::int64_t data_end = 0;
  {
    std::set<std::pair<int, std::optional<std::string>>> keys;
    for (std::size_t t : L.tracks) {
      for (const auto& iv : file.tracks[t].intervals) {
        data_end = std::max(data_end, iv.end);
        if (iv.confidence < 1.0) p.any_low_confidence = true;
        keys.emplace(iv.level, iv.stream);
      }
    }
    for (const auto& [level, stream] : keys) p.lanes.push_back({level, stream});
    std::sort(p.lanes.begin(), p.lanes.end(), lane_before);
    for (std::size_t b : p.belief_sets) data_end = std::max(data_end, file.belief_sets[b].end());
  }

  // Visible time range.
  const double data_end_s = static_cast<double>(data_end) * file.dt;
  L.from = opt.from.value_or(0.0);
  if (!std::isfinite(L.from)) return R::fail("--from must be a finite number of seconds");
  L.to = opt.to ? *opt.to : (data_end_s > L.from ? data_end_s : L.from + 1.0);
  if (!std::isfinite(L.to)) return R::fail("the time range is not finite");
  if (!(L.to > L.from)) {
    return R::fail(fmt::format("the end of the time range ({} s) must be after its start ({} s)",
                               L.to, L.from));
  }

  // Left margin: lane names, then (with several tracks) track names.
  int name_w = detail::text_size("t [s]", st.text).width;
  for (const auto& k : p.lanes)
    name_w = std::max(name_w, detail::text_size(lane_name(k), st.text).width);
  for (std::size_t b : p.belief_sets) {
    name_w = std::max(name_w, detail::text_size(belief_name(file.belief_sets[b]), st.text).width);
  }
  int track_w = 0;
  if (L.tracks.size() >= 2) {
    for (std::size_t t : L.tracks) {
      track_w = std::max(track_w, detail::text_size(file.tracks[t].name, st.small).width);
    }
  }
  // The margin takes at most a third of the width; longer names are shortened with "..".
  const int margin_cap = opt.width / 3;
  if (name_w + track_w + 3 * st.pad > margin_cap) {
    int excess = name_w + track_w + 3 * st.pad - margin_cap;
    int cut_track = std::min(track_w / 2, excess / 2);
    track_w -= cut_track;
    name_w = std::max(st.pad, name_w - (excess - cut_track));
  }
  p.name_col_x = st.pad;
  p.name_col_w = name_w;
  p.track_col_x = p.name_col_x + name_w + st.pad;
  p.track_col_w = track_w;
  const int left = p.track_col_x + track_w + (track_w > 0 ? st.pad : 0);
  const int right_margin = detail::scaled(28, st.ui);
  const int plot_w = opt.width - left - right_margin;
  if (plot_w < 100)
    return R::fail("the chart is too narrow for its lane names: use a larger width");

  // Row duration.
  const double span = L.to - L.from;
  if (!opt.wrap) {
    L.row_seconds = span;
  } else if (opt.row_seconds) {
    if (!(*opt.row_seconds > 0) || !std::isfinite(*opt.row_seconds)) {
      return R::fail("the row duration must be a positive number of seconds");
    }
    L.row_seconds = *opt.row_seconds;
  } else if (span * auto_wrap_min_pixels_per_second <= plot_w) {
    L.row_seconds = span;
  } else {
    L.row_seconds = nice_row_durations.front();
    for (double d : nice_row_durations) {
      if (plot_w / d >= auto_wrap_min_pixels_per_second) L.row_seconds = d;
    }
  }
  const double row_count_d = std::max(1.0, std::ceil(span / L.row_seconds - 1e-9));

  // Heights.
  const int n_tracks = static_cast<int>(L.tracks.size());
  int lanes_h = 0;
  for (std::size_t i = 0; i < p.lanes.size(); ++i) {
    if (i > 0) lanes_h += p.lanes[i].level != p.lanes[i - 1].level ? st.level_gap : 0;
    lanes_h += n_tracks * st.sub_lane_h + std::max(0, n_tracks - 1) * st.sub_lane_gap;
    if (n_tracks >= 2) lanes_h += st.mismatch_gap + st.mismatch_h;
    lanes_h += st.lane_gap;
  }
  int beliefs_h = static_cast<int>(p.belief_sets.size()) * (st.belief_h + st.lane_gap);
  if (!p.belief_sets.empty() && !p.lanes.empty()) beliefs_h += st.level_gap - st.lane_gap;
  int content_h = lanes_h + beliefs_h;
  if (content_h == 0) content_h = st.sub_lane_h;  // room for a "no intervals" note
  const int row_h = content_h + st.axis_h + st.row_gap;

  const int title_h = detail::line_height(st.title) + 2 * st.pad;
  L.title = {st.pad, 0, opt.width - 2 * st.pad, title_h};

  // Title texts.
  if (opt.title) {
    p.title = *opt.title;
  } else {
    std::string names;
    for (std::size_t i = 0; i < L.tracks.size(); ++i) {
      names += (i ? " vs " : "") + file.tracks[L.tracks[i]].name;
    }
    p.title = names.empty() ? file.task : fmt::format("{}: {}", file.task, names);
  }
  p.subtitle = fmt::format("{:g} - {:g} s, dt {:g} s", L.from, L.to, file.dt);

  int legend_h = 0;
  if (opt.legend) {
    auto items = legend_items(p, file);
    legend_h = place_legend(items, st, opt.width, title_h);
    if (legend_h > 0) L.legend = {st.pad, title_h, opt.width - 2 * st.pad, legend_h};
  }
  const int top = title_h + legend_h + st.pad;

  const double height_d = top + row_count_d * row_h;
  if (std::string e = detail::check_size(opt.width, height_d); !e.empty()) {
    return R::fail(e + fmt::format(" ({:.0f} rows of {:g} s): crop with --from/--to or change "
                                   "--row-seconds",
                                   row_count_d, L.row_seconds));
  }
  L.height = static_cast<int>(height_d);
  const int rows = static_cast<int>(row_count_d);

  // Tick step: ticks at least a label width (plus room) apart.
  const double px_per_s = plot_w / L.row_seconds;
  double min_gap_px = detail::scaled(70, st.ui);
  double step = nice_step(min_gap_px / px_per_s);
  for (int i = 0; i < 3; ++i) {
    int label_w = std::max(detail::text_size(tick_text(L.to, step), st.text).width,
                           detail::text_size(tick_text(L.from, step), st.text).width);
    double need = std::max<double>(min_gap_px, label_w + 3 * st.pad);
    double next = nice_step(need / px_per_s);
    if (next == step) break;
    step = next;
  }
  L.tick_step = step;

  L.rows.reserve(rows);
  for (int r = 0; r < rows; ++r) {
    row_layout row;
    row.t0 = L.from + r * L.row_seconds;
    row.t1 = row.t0 + L.row_seconds;
    row.end = std::min(row.t1, L.to);
    const int y0 = top + r * row_h;
    int y = y0;
    for (std::size_t i = 0; i < p.lanes.size(); ++i) {
      if (i > 0 && p.lanes[i].level != p.lanes[i - 1].level) y += st.level_gap;
      lane_layout lane;
      lane.level = p.lanes[i].level;
      lane.stream = p.lanes[i].stream;
      const int lane_top = y;
      for (int t = 0; t < n_tracks; ++t) {
        if (t > 0) y += st.sub_lane_gap;
        lane.tracks.push_back({left, y, plot_w, st.sub_lane_h});
        y += st.sub_lane_h;
      }
      if (n_tracks >= 2) {
        y += st.mismatch_gap;
        lane.mismatch = rect{left, y, plot_w, st.mismatch_h};
        y += st.mismatch_h;
      }
      lane.name = {p.name_col_x, lane_top, p.name_col_w, y - lane_top};
      y += st.lane_gap;
      row.lanes.push_back(std::move(lane));
    }
    if (!p.belief_sets.empty() && !p.lanes.empty()) y += st.level_gap - st.lane_gap;
    for (std::size_t b : p.belief_sets) {
      row.beliefs.push_back({b, {left, y, plot_w, st.belief_h}});
      y += st.belief_h + st.lane_gap;
    }
    if (y == y0) y += st.sub_lane_h;
    row.axis_y = y;
    row.plot = {left, y0, plot_w, y - y0};
    for (double v : ticks_between(row.t0, row.end, step)) {
      row.ticks.push_back({v, row.column_of(v), tick_text(v, step)});
    }
    L.rows.push_back(std::move(row));
  }
  return R::ok(std::move(p));
}

// Where the two tracks' label sets differ, as merged half-open sample ranges. Each interval is
// (start, end, label index).
using span_list = std::vector<std::pair<std::int64_t, std::int64_t>>;
struct labelled_span {
  std::int64_t start, end;
  std::size_t label;
};

span_list disagreements(const std::vector<labelled_span>& a, const std::vector<labelled_span>& b,
                        std::size_t label_count) {
  struct event {
    std::int64_t at;
    int side;   // 0: a, 1: b
    int delta;  // +1 start, -1 end
    std::size_t label;
  };
  std::vector<event> events;
  events.reserve(2 * (a.size() + b.size()));
  for (const auto& s : a) {
    events.push_back({s.start, 0, +1, s.label});
    events.push_back({s.end, 0, -1, s.label});
  }
  for (const auto& s : b) {
    events.push_back({s.start, 1, +1, s.label});
    events.push_back({s.end, 1, -1, s.label});
  }
  std::sort(events.begin(), events.end(), [](const event& x, const event& y) {
    if (x.at != y.at) return x.at < y.at;
    if (x.side != y.side) return x.side < y.side;
    if (x.label != y.label) return x.label < y.label;
    return x.delta < y.delta;
  });
  std::vector<int> count_a(label_count + 1, 0), count_b(label_count + 1, 0);
  int differing = 0;  // labels present on exactly one side
  auto differs = [&](std::size_t l) { return (count_a[l] > 0) != (count_b[l] > 0); };
  span_list out;
  for (std::size_t i = 0; i < events.size();) {
    const std::int64_t at = events[i].at;
    for (; i < events.size() && events[i].at == at; ++i) {
      const event& e = events[i];
      const bool before = differs(e.label);
      (e.side == 0 ? count_a : count_b)[e.label] += e.delta;
      const bool after = differs(e.label);
      differing += static_cast<int>(after) - static_cast<int>(before);
    }
    if (differing > 0 && i < events.size()) {
      const std::int64_t next = events[i].at;
      if (!out.empty() && out.back().second == at) {
        out.back().second = next;
      } else {
        out.emplace_back(at, next);
      }
    }
  }
  return out;
}

span_list merge_spans(span_list spans) {
  std::sort(spans.begin(), spans.end());
  span_list out;
  for (const auto& s : spans) {
    if (!out.empty() && s.first <= out.back().second) {
      out.back().second = std::max(out.back().second, s.second);
    } else {
      out.push_back(s);
    }
  }
  return out;
}

// Columns [c0, c1) whose centres fall in the time range [a, b) of a row, at least one column.
std::pair<int, int> columns_of(const row_layout& row, double a, double b) {
  double xa = row.x_of(a), xb = row.x_of(b);
  int c0 = detail::to_px(std::ceil(xa - 0.5));
  int c1 = detail::to_px(std::ceil(xb - 0.5));
  if (c1 <= c0) {
    c0 = detail::to_px(std::floor((xa + xb) / 2));
    c1 = c0 + 1;
  }
  c0 = std::max(c0, row.plot.x);
  c1 = std::min(c1, row.plot.right());
  return {c0, c1};
}

// Calls f(row index, a, b) for each row that the time range [a, b) reaches, with [a, b) clipped
// to the row and to the visible range.
template <class F>
void for_each_row_piece(const chart_layout& L, double a, double b, F&& f) {
  a = std::max(a, L.from);
  b = std::min(b, L.to);
  if (!(b > a)) return;
  const double n = static_cast<double>(L.rows.size());
  double r0 = std::clamp(std::floor((a - L.from) / L.row_seconds), 0.0, n - 1);
  double r1 = std::clamp(std::ceil((b - L.from) / L.row_seconds) - 1, 0.0, n - 1);
  for (auto r = static_cast<std::size_t>(r0); r <= static_cast<std::size_t>(r1); ++r) {
    const row_layout& row = L.rows[r];
    double pa = std::max(a, row.t0), pb = std::min(b, row.end);
    if (pb > pa) f(r, pa, pb);
  }
}

void draw_beliefs(cv::Mat& img, const plan& p, const runtime::beliefs& bel, const row_layout& row,
                  const rect& box, const std::vector<double>& prefix) {
  const chart_layout& L = p.layout;
  const std::size_t n_labels = bel.labels.size();
  const std::size_t n_rows = bel.rows();
  if (n_labels == 0 || n_rows == 0) return;
  std::vector<rgb> colours(n_labels);
  for (std::size_t l = 0; l < n_labels; ++l) {
    auto it = p.label_index.find(bel.labels[l]);
    colours[l] = label_colour(it == p.label_index.end() ? L.labels.size() + l : it->second);
    // The reserved "(ended)" and "(none)" columns are the absence of a label: light grey.
    if (bel.labels[l] == runtime::beliefs_ended_column || bel.labels[l] == runtime::beliefs_none_column)
      colours[l] = rgb{225, 225, 225};
  }
  const double px_per_s = row.plot.width / (row.t1 - row.t0);
  const double begin_s = static_cast<double>(bel.start) * L.dt;
  const double end_s = static_cast<double>(bel.end()) * L.dt;
  auto [c_first, c_last] = columns_of(row, std::max(row.t0, begin_s), std::min(row.end, end_s));
  if (!(std::min(row.end, end_s) > std::max(row.t0, begin_s))) return;
  std::vector<double> mean(n_labels);
  const int bottom = box.bottom();
  for (int c = c_first; c < c_last; ++c) {
    const double ta = row.t0 + (c - row.plot.x) / px_per_s;
    const double tb = ta + 1.0 / px_per_s;
    auto first = static_cast<std::int64_t>(std::floor(ta / L.dt));
    auto last = static_cast<std::int64_t>(std::ceil(tb / L.dt));  // exclusive
    first = std::max(first, bel.start);
    last = std::min(last, bel.end());
    if (last <= first) continue;
    if (last - first <= 2) {
      // A column no wider than a sample or two shows the sample under its centre.
      auto centre = static_cast<std::int64_t>(std::floor((ta + tb) / 2 / L.dt));
      centre = std::clamp(centre, first, last - 1);
      const std::size_t r = static_cast<std::size_t>(centre - bel.start);
      for (std::size_t l = 0; l < n_labels; ++l) mean[l] = bel.at(r, l);
    } else {
      // A wider column shows the mean belief over its samples (still a distribution).
      const std::size_t r0 = static_cast<std::size_t>(first - bel.start);
      const std::size_t r1 = static_cast<std::size_t>(last - bel.start);
      for (std::size_t l = 0; l < n_labels; ++l) {
        mean[l] = (prefix[r1 * n_labels + l] - prefix[r0 * n_labels + l]) / double(r1 - r0);
      }
    }
    double total = 0;
    for (double v : mean) total += std::max(0.0, v);
    if (!(total > 0)) continue;
    double cum = 0;
    int y_low = bottom;
    for (std::size_t l = 0; l < n_labels; ++l) {
      cum += std::max(0.0, mean[l]) / total;
      const int y_high = bottom - static_cast<int>(std::lround(std::min(cum, 1.0) * box.height));
      const cv::Vec3b px(colours[l].b, colours[l].g, colours[l].r);
      for (int y = y_high; y < y_low; ++y) img.at<cv::Vec3b>(y, c) = px;
      y_low = y_high;
    }
  }
}

}  // namespace

double row_layout::x_of(double seconds) const {
  return plot.x + (seconds - t0) * plot.width / (t1 - t0);
}

int row_layout::column_of(double seconds) const {
  return detail::to_px(std::floor(x_of(seconds)));
}

std::optional<std::size_t> chart_layout::row_of(double seconds) const {
  if (rows.empty() || !(seconds >= from) || !(seconds <= to)) return std::nullopt;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (seconds < rows[r].t1) return r;
  }
  return rows.size() - 1;
}

std::size_t chart_layout::label_index(std::string_view label) const {
  auto it = std::find(labels.begin(), labels.end(), label);
  return static_cast<std::size_t>(it - labels.begin());
}

rgb chart_layout::colour_of(std::string_view label) const {
  return label_colour(label_index(label));
}

result<chart_layout> compute_layout(const intervals_file& file, const render_options& options) {
  auto p = make_plan(file, options);
  if (!p) return result<chart_layout>::fail(p);
  return result<chart_layout>::ok(std::move(p.value->layout));
}

result<std::string> render_timeline(const intervals_file& file, const render_options& options) {
  auto planned = make_plan(file, options);
  if (!planned) return result<std::string>::fail(planned);
  const plan& p = *planned;
  const chart_layout& L = p.layout;
  const style& st = p.st;

  cv::Mat img(L.height, L.width, CV_8UC3, detail::bgr(background));

  // Title, and the range on the right when it fits.
  {
    const int baseline = L.title.y + st.pad + detail::text_size("Ag", st.title).height;
    const int sub_w = detail::text_size(p.subtitle, st.text).width;
    int title_room = L.title.width - sub_w - 3 * st.pad;
    bool with_sub = detail::text_size(p.title, st.title).width <= title_room;
    std::string title = detail::fit_text(p.title, st.title, with_sub ? title_room : L.title.width);
    detail::draw_text(img, title, L.title.x, baseline, st.title, text_colour);
    if (with_sub) {
      detail::draw_text(img, p.subtitle, L.title.right() - sub_w, baseline, st.text,
                        muted_text_colour);
    }
  }

  // Legend.
  if (L.legend.height > 0) {
    auto items = legend_items(p, file);
    place_legend(items, st, L.width, L.legend.y);
    const int text_h = detail::text_size("Ag", st.text).height;
    for (const auto& item : items) {
      if (item.bar) {
        int h = std::max(2, st.swatch / 3);
        detail::fill(img, {item.x, item.y + (st.swatch - h) / 2, st.swatch, h}, item.colour);
      } else {
        detail::fill(img, {item.x, item.y, st.swatch, st.swatch}, item.colour);
      }
      detail::draw_text(img, item.text, item.x + st.swatch + st.pad / 2,
                        item.y + (st.swatch + text_h) / 2, st.text, text_colour);
    }
  }

  // Interval spans per (lane, drawn track), with label indices.
  const std::size_t n_lanes = p.lanes.size();
  const std::size_t n_tracks = L.tracks.size();
  std::vector<std::vector<const interval*>> per_lane(n_lanes * n_tracks);
  {
    std::map<std::pair<int, std::optional<std::string>>, std::size_t> lane_index;
    for (std::size_t k = 0; k < n_lanes; ++k)
      lane_index.emplace(std::pair{p.lanes[k].level, p.lanes[k].stream}, k);
    for (std::size_t t = 0; t < n_tracks; ++t) {
      for (const auto& iv : file.tracks[L.tracks[t]].intervals) {
        const std::size_t k = lane_index.at({iv.level, iv.stream});
        per_lane[k * n_tracks + t].push_back(&iv);
      }
    }
  }
  auto index_of = [&](const std::string& label) {
    auto it = p.label_index.find(label);
    return it == p.label_index.end() ? L.labels.size() : it->second;
  };

  // Mismatch spans per lane: where any track's labels differ from the first track's.
  std::vector<span_list> mismatch(n_lanes);
  if (n_tracks >= 2) {
    for (std::size_t k = 0; k < n_lanes; ++k) {
      auto spans_of = [&](std::size_t t) {
        std::vector<labelled_span> out;
        for (const interval* iv : per_lane[k * n_tracks + t]) {
          out.push_back({iv->start, iv->end, index_of(iv->label)});
        }
        return out;
      };
      const auto reference = spans_of(0);
      span_list all;
      for (std::size_t t = 1; t < n_tracks; ++t) {
        // `predicted` (the filter's) covers the time after the last filtered sample: comparing
        // it with the truth over the whole chart would mark everything before it.
        if (file.tracks[L.tracks[t]].name == "predicted") continue;
        auto d = disagreements(reference, spans_of(t), L.labels.size());
        all.insert(all.end(), d.begin(), d.end());
      }
      mismatch[k] = merge_spans(std::move(all));
    }
  }

  // Belief prefix sums, once per drawn set: prefix[r * L + l] = sum of rows < r.
  std::vector<std::vector<double>> prefix(file.belief_sets.size());
  for (std::size_t b : p.belief_sets) {
    const auto& bel = file.belief_sets[b];
    const std::size_t n = bel.labels.size(), rows = bel.rows();
    auto& pre = prefix[b];
    pre.assign((rows + 1) * n, 0.0);
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t l = 0; l < n; ++l) pre[(r + 1) * n + l] = pre[r * n + l] + bel.at(r, l);
    }
  }

  // Row furniture: lane backgrounds, grid, axis, names.
  const int text_h = detail::text_size("Ag", st.text).height;
  const int small_h = detail::text_size("Ag", st.small).height;
  for (const row_layout& row : L.rows) {
    const int x_end = std::min(row.plot.right(), detail::to_px(std::ceil(row.x_of(row.end))));
    for (const auto& lane : row.lanes) {
      for (const rect& sub : lane.tracks) {
        detail::fill(img, {sub.x, sub.y, x_end - sub.x, sub.height}, lane_background);
      }
    }
    for (const auto& strip : row.beliefs) {
      detail::fill(img, {strip.box.x, strip.box.y, x_end - strip.box.x, strip.box.height},
                   lane_background);
    }
    for (const auto& tk : row.ticks) {
      for (const auto& lane : row.lanes) {
        for (const rect& sub : lane.tracks)
          detail::vline(img, tk.position, sub.y, sub.bottom(), grid_colour);
      }
    }
    // Axis.
    detail::hline(img, row.plot.x, x_end, row.axis_y, axis_colour);
    for (const auto& tk : row.ticks) {
      detail::vline(img, tk.position, row.axis_y, row.axis_y + st.tick_len, axis_colour);
      const int w = detail::text_size(tk.text, st.text).width;
      const int x = std::clamp(tk.position - w / 2, 0, L.width - w - 1);
      detail::draw_text(img, tk.text, x, row.axis_y + st.tick_len + st.pad / 2 + text_h, st.text,
                        text_colour);
    }
    detail::draw_text(img, "t [s]", p.name_col_x, row.axis_y + st.tick_len + st.pad / 2 + text_h,
                      st.text, muted_text_colour);
    // Lane and track names.
    for (std::size_t k = 0; k < row.lanes.size(); ++k) {
      const auto& lane = row.lanes[k];
      const rect& first = lane.tracks.front();
      std::string name = detail::fit_text(lane_name(p.lanes[k]), st.text, p.name_col_w);
      detail::draw_text(img, name, p.name_col_x, first.y + (first.height + text_h) / 2, st.text,
                        text_colour);
      if (n_tracks >= 2 && p.track_col_w > 0) {
        for (std::size_t t = 0; t < n_tracks; ++t) {
          const rect& sub = lane.tracks[t];
          std::string tn = detail::fit_text(file.tracks[L.tracks[t]].name, st.small, p.track_col_w);
          const int w = detail::text_size(tn, st.small).width;
          detail::draw_text(img, tn, p.track_col_x + p.track_col_w - w,
                            sub.y + (sub.height + small_h) / 2, st.small, muted_text_colour);
        }
      }
    }
    for (const auto& strip : row.beliefs) {
      std::string name =
          detail::fit_text(belief_name(file.belief_sets[strip.belief_set]), st.text, p.name_col_w);
      detail::draw_text(img, name, p.name_col_x, strip.box.y + (strip.box.height + text_h) / 2,
                        st.text, text_colour);
    }
    if (row.lanes.empty() && row.beliefs.empty()) {
      detail::draw_text(img, "no intervals", row.plot.x, row.plot.y + (st.sub_lane_h + text_h) / 2,
                        st.text, muted_text_colour);
    }
  }

  // Interval boxes. Intervals of one lane and track that overlap in time (composite instances of
  // two hands, say) are packed into thin sub-rows of the track, first fit in order of start, so
  // that none hides another; a lane without overlaps uses the track's full height.
  for (std::size_t k = 0; k < n_lanes; ++k) {
    for (std::size_t t = 0; t < n_tracks; ++t) {
      const auto& ivs = per_lane[k * n_tracks + t];
      std::vector<std::size_t> order(ivs.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
        return ivs[x]->start < ivs[y]->start;
      });
      std::vector<std::size_t> sub_row(ivs.size(), 0);
      std::vector<std::int64_t> row_end;  // end of the last interval placed in each sub-row
      for (std::size_t i : order) {
        std::size_t r = 0;
        while (r < row_end.size() && row_end[r] > ivs[i]->start) ++r;
        if (r == row_end.size()) row_end.push_back(ivs[i]->end);
        else row_end[r] = ivs[i]->end;
        sub_row[i] = r;
      }
      const int n_sub = std::max<int>(1, static_cast<int>(row_end.size()));
      for (std::size_t i = 0; i < ivs.size(); ++i) {
        const interval* iv = ivs[i];
        const int sub_index = static_cast<int>(sub_row[i]);
        const rgb fill = blend(label_colour(index_of(iv->label)), lane_background,
                               confidence_alpha(iv->confidence));
        const double a = static_cast<double>(iv->start) * L.dt;
        const double b = static_cast<double>(iv->end) * L.dt;
        for_each_row_piece(L, a, b, [&](std::size_t r, double pa, double pb) {
          const rect& sub = L.rows[r].lanes[k].tracks[t];
          auto [c0, c1] = columns_of(L.rows[r], pa, pb);
          if (c1 <= c0) return;
          const int y0 = sub.y + sub.height * sub_index / n_sub;
          const int y1 = sub.y + sub.height * (sub_index + 1) / n_sub;
          rect box{c0, y0, c1 - c0, std::max(1, y1 - y0)};
          detail::fill(img, box, fill);
          // A pale first column separates back-to-back intervals of the same label.
          if (pa == a && box.width >= 4) detail::vline(img, c0, box.y, box.bottom(), background);
          detail::draw_text_in(img, iv->label, box, st.small, text_on(fill), st.pad / 2);
        });
      }
    }
    for (const auto& [s0, s1] : mismatch[k]) {
      for_each_row_piece(L, static_cast<double>(s0) * L.dt, static_cast<double>(s1) * L.dt,
                         [&](std::size_t r, double pa, double pb) {
                           const rect& m = *L.rows[r].lanes[k].mismatch;
                           auto [c0, c1] = columns_of(L.rows[r], pa, pb);
                           detail::fill(img, {c0, m.y, c1 - c0, m.height}, mismatch_colour);
                         });
    }
  }

  for (const row_layout& row : L.rows) {
    for (const auto& strip : row.beliefs) {
      draw_beliefs(img, p, file.belief_sets[strip.belief_set], row, strip.box,
                   prefix[strip.belief_set]);
    }
  }

  return detail::encode_png(img);
}

}  // namespace maherp::timeline
