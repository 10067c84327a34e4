// Line plots and confusion-matrix heat maps on the chart helpers.
#include "maherp/timeline/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "canvas.hpp"
#include "maherp/timeline/palette.hpp"
#include "maherp/timeline/ticks.hpp"

namespace maherp::timeline {
namespace {

struct plot_style {
  double ui = 1;
  detail::font text, small, title;
  int pad = 0, swatch = 0, tick_len = 0;
};

plot_style make_style(int width, int height) {
  plot_style s;
  // Plots are smaller than timelines: size text for a 900 px wide plot.
  s.ui = detail::ui_scale(std::min(width * 1600 / 900, height * 1600 / 560));
  const double ui = s.ui;
  std::tie(s.text, s.small, s.title) = detail::chart_fonts(ui);
  s.pad = detail::scaled(8, ui);
  s.swatch = detail::scaled(12, ui);
  s.tick_len = detail::scaled(5, ui);
  return s;
}

std::string check_plot_size(const plot_options& o) {
  if (o.width < min_image_width || o.height < 200) {
    return fmt::format("a plot needs at least {} x 200 pixels, not {} x {}", min_image_width,
                       o.width, o.height);
  }
  return detail::check_size(o.width, o.height);
}

struct axis_range {
  double lo, hi, step;
};

// A nice range and step for about `target` ticks; ends given by the caller are kept as they are.
axis_range nice_range(double lo, double hi, std::optional<double> fixed_lo,
                      std::optional<double> fixed_hi, int target) {
  if (fixed_lo) lo = *fixed_lo;
  if (fixed_hi) hi = *fixed_hi;
  if (!(hi > lo)) {
    double c = std::isfinite(lo) ? lo : 0.0;
    double half = std::max(0.5, std::abs(c) * 0.1);
    if (!fixed_lo) lo = c - half;
    if (!fixed_hi) hi = c + half;
    if (!(hi > lo)) hi = lo + 1;  // both fixed and equal
  }
  double step = nice_step((hi - lo) / std::max(2, target));
  if (!fixed_lo) lo = std::floor(lo / step + 1e-9) * step;
  if (!fixed_hi) hi = std::ceil(hi / step - 1e-9) * step;
  return {lo, hi, step};
}

struct line_plan {
  plot_layout layout;
  plot_style st;
  int title_h = 0;
  struct item {
    std::string text;
    int x, y;
  };
  std::vector<item> legend;
};

result<line_plan> make_line_plan(const line_plot& lp, const plot_options& o) {
  using R = result<line_plan>;
  if (std::string e = check_plot_size(o); !e.empty()) return R::fail(e);
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : lp.lines) {
    if (s.x.size() != s.y.size()) {
      return R::fail(fmt::format("series '{}' has {} x values and {} y values", s.name, s.x.size(),
                                 s.y.size()));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]);
      yhi = std::max(yhi, s.y[i]);
    }
  }
  for (auto v : {lp.x_min, lp.x_max, lp.y_min, lp.y_max}) {
    if (v && !std::isfinite(*v)) return R::fail("axis limits must be finite");
  }
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;  // no data: an empty unit frame
  if (lp.x_min && lp.x_max && !(*lp.x_max > *lp.x_min)) return R::fail("x_max must exceed x_min");
  if (lp.y_min && lp.y_max && !(*lp.y_max > *lp.y_min)) return R::fail("y_max must exceed y_min");

  line_plan p;
  p.st = make_style(o.width, o.height);
  const auto& st = p.st;
  plot_layout& L = p.layout;
  L.width = o.width;
  L.height = o.height;

  const int x_target = std::max(2, (o.width - 150) / detail::scaled(110, st.ui));
  const int y_target = std::max(2, (o.height - 150) / detail::scaled(60, st.ui));
  auto xr = nice_range(xlo, xhi, lp.x_min, lp.x_max, x_target);
  auto yr = nice_range(ylo, yhi, lp.y_min, lp.y_max, y_target);
  L.x_min = xr.lo, L.x_max = xr.hi, L.y_min = yr.lo, L.y_max = yr.hi;

  p.title_h = lp.title.empty() ? st.pad : detail::line_height(st.title) + 2 * st.pad;
  // Legend: a flow of swatches under the title.
  int legend_h = 0;
  if (!lp.lines.empty()) {
    const int line = std::max(st.swatch, detail::line_height(st.text)) + st.pad / 2;
    int x = st.pad * 2, y = p.title_h;
    for (const auto& s : lp.lines) {
      int w = st.swatch * 2 + st.pad / 2 + detail::text_size(s.name, st.text).width;
      if (x > st.pad * 2 && x + w > o.width - st.pad) {
        x = st.pad * 2;
        y += line;
      }
      p.legend.push_back({s.name, x, y});
      x += w + st.pad * 2;
    }
    legend_h = y + line - p.title_h + st.pad / 2;
    L.legend = {st.pad, p.title_h, o.width - 2 * st.pad, legend_h};
  }

  std::vector<double> yv = ticks_between(yr.lo, yr.hi, yr.step);
  int y_label_w = 0;
  for (double v : yv)
    y_label_w = std::max(y_label_w, detail::text_size(tick_text(v, yr.step), st.text).width);
  const int text_line = detail::line_height(st.text);
  const int left =
      st.pad + (lp.y_label.empty() ? 0 : text_line + st.pad) + y_label_w + st.pad + st.tick_len;
  const int bottom =
      st.tick_len + st.pad / 2 + text_line + (lp.x_label.empty() ? 0 : text_line + st.pad) + st.pad;
  const int top = p.title_h + legend_h + st.pad;
  const int right = detail::scaled(30, st.ui);
  L.plot = {left, top, o.width - left - right, o.height - top - bottom};
  if (L.plot.width < 50 || L.plot.height < 50)
    return R::fail("the plot is too small for its labels");

  for (double v : ticks_between(xr.lo, xr.hi, xr.step)) {
    L.x_ticks.push_back({v, detail::to_px(std::floor(L.x_of(v))), tick_text(v, xr.step)});
  }
  for (double v : yv)
    L.y_ticks.push_back({v, detail::to_px(std::floor(L.y_of(v))), tick_text(v, yr.step)});
  return R::ok(std::move(p));
}

// Blues from ColorBrewer (9 classes), interpolated.
constexpr std::array<rgb, 9> blues = {{{247, 251, 255},
                                       {222, 235, 247},
                                       {198, 219, 239},
                                       {158, 202, 225},
                                       {107, 174, 214},
                                       {66, 146, 198},
                                       {33, 113, 181},
                                       {8, 81, 156},
                                       {8, 48, 107}}};

}  // namespace

double plot_layout::x_of(double x) const {
  return plot.x + (x - x_min) * plot.width / (x_max - x_min);
}

// Row of value y: y_max at the top edge of the plot, y_min at its bottom edge.
double plot_layout::y_of(double y) const {
  return plot.y + (y_max - y) * plot.height / (y_max - y_min);
}

result<plot_layout> compute_line_plot_layout(const line_plot& plot, const plot_options& options) {
  auto p = make_line_plan(plot, options);
  if (!p) return result<plot_layout>::fail(p);
  return result<plot_layout>::ok(std::move(p.value->layout));
}

namespace {

// Draws one planned line plot into `img` (L.width x L.height, background already painted).
void draw_line_plot(cv::Mat& img, const line_plot& lp, const line_plan& p) {
  const plot_layout& L = p.layout;
  const auto& st = p.st;
  const int text_h = detail::text_size("Ag", st.text).height;

  if (!lp.title.empty()) {
    detail::draw_text(img, detail::fit_text(lp.title, st.title, L.width - 2 * st.pad), st.pad,
                      st.pad + detail::text_size("Ag", st.title).height, st.title, text_colour);
  }
  const int thickness = std::max(2, detail::scaled(2, st.ui));
  for (std::size_t i = 0; i < p.legend.size(); ++i) {
    const auto& item = p.legend[i];
    const rgb c = i < lp.lines.size() && lp.lines[i].colour ? *lp.lines[i].colour : label_colour(i);
    const int cy = item.y + st.swatch / 2;
    cv::line(img, {item.x, cy}, {item.x + 2 * st.swatch, cy}, detail::bgr(c), thickness,
             cv::LINE_AA);
    detail::draw_text(img, item.text, item.x + 2 * st.swatch + st.pad / 2,
                      item.y + (st.swatch + text_h) / 2, st.text, text_colour);
  }

  detail::fill(img, L.plot, lane_background);
  for (const auto& t : L.x_ticks)
    detail::vline(img, t.position, L.plot.y, L.plot.bottom(), grid_colour);
  for (const auto& t : L.y_ticks)
    detail::hline(img, L.plot.x, L.plot.right(), t.position, grid_colour);

  // Lines, drawn inside the plot area only (a fixed range may cut data off).
  cv::Mat area = img(cv::Rect(L.plot.x, L.plot.y, L.plot.width, L.plot.height));
  constexpr int shift = 4;  // sub-pixel coordinates: 1/16 px
  auto point = [&](double x, double y) {
    return cv::Point(detail::to_px((L.x_of(x) - L.plot.x) * (1 << shift)),
                     detail::to_px((L.y_of(y) - L.plot.y) * (1 << shift)));
  };
  for (std::size_t i = 0; i < lp.lines.size(); ++i) {
    const auto& s = lp.lines[i];
    const cv::Scalar c = detail::bgr(s.colour.value_or(label_colour(i)));
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (run.size() >= 2) {
        cv::polylines(area, run, false, c, thickness, cv::LINE_AA, shift);
      }
      run.clear();
    };
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) {
        flush();
        continue;
      }
      run.push_back(point(s.x[k], s.y[k]));
    }
    flush();
    if (s.x.size() <= 40) {
      for (std::size_t k = 0; k < s.x.size(); ++k) {
        if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
        cv::circle(area, point(s.x[k], s.y[k]), (thickness + 2) << shift, c, cv::FILLED,
                   cv::LINE_AA, shift);
      }
    }
  }

  // Frame, ticks, labels.
  detail::hline(img, L.plot.x, L.plot.right(), L.plot.bottom(), axis_colour);
  detail::vline(img, L.plot.x - 1, L.plot.y, L.plot.bottom() + 1, axis_colour);
  for (const auto& t : L.x_ticks) {
    detail::vline(img, t.position, L.plot.bottom(), L.plot.bottom() + st.tick_len, axis_colour);
    const int w = detail::text_size(t.text, st.text).width;
    detail::draw_text(img, t.text, std::clamp(t.position - w / 2, 0, L.width - w - 1),
                      L.plot.bottom() + st.tick_len + st.pad / 2 + text_h, st.text, text_colour);
  }
  for (const auto& t : L.y_ticks) {
    detail::hline(img, L.plot.x - 1 - st.tick_len, L.plot.x - 1, t.position, axis_colour);
    const int w = detail::text_size(t.text, st.text).width;
    detail::draw_text(img, t.text, L.plot.x - 1 - st.tick_len - st.pad / 2 - w,
                      t.position + text_h / 2, st.text, text_colour);
  }
  if (!lp.x_label.empty()) {
    std::string text = detail::fit_text(lp.x_label, st.text, L.plot.width);
    const int w = detail::text_size(text, st.text).width;
    detail::draw_text(img, text, L.plot.centre_x() - w / 2, L.height - st.pad - 2, st.text,
                      text_colour);
  }
  if (!lp.y_label.empty()) {
    std::string text = detail::fit_text(lp.y_label, st.text, L.plot.height);
    detail::draw_text_vertical(img, text, st.pad + detail::line_height(st.text) / 2,
                               L.plot.centre_y(), st.text, text_colour, background);
  }
}

}  // namespace

result<std::string> render_line_plot(const line_plot& lp, const plot_options& options) {
  auto planned = make_line_plan(lp, options);
  if (!planned) return result<std::string>::fail(planned);
  cv::Mat img(planned->layout.height, planned->layout.width, CV_8UC3, detail::bgr(background));
  draw_line_plot(img, lp, *planned);
  return detail::encode_png(img);
}

result<std::string> render_line_plots(const std::vector<line_plot>& plots,
                                      const plot_options& options) {
  using R = result<std::string>;
  if (plots.empty()) return R::fail("no plot to draw");
  if (std::string e = detail::check_size(options.width, double(options.height) * double(plots.size()));
      !e.empty())
    return R::fail(e);
  std::vector<line_plan> plans;
  for (const auto& lp : plots) {
    auto planned = make_line_plan(lp, options);
    if (!planned) return R::fail(planned);
    plans.push_back(std::move(*planned.value));
  }
  cv::Mat img(options.height * int(plots.size()), options.width, CV_8UC3, detail::bgr(background));
  for (std::size_t i = 0; i < plots.size(); ++i) {
    cv::Mat panel = img(cv::Rect(0, int(i) * options.height, options.width, options.height));
    draw_line_plot(panel, plots[i], plans[i]);
  }
  return detail::encode_png(img);
}

// ---- Confusion matrix ------------------------------------------------------------------------

result<confusion_scores> score(const confusion_matrix& m) {
  using R = result<confusion_scores>;
  const std::size_t n = m.labels.size();
  if (m.counts.size() != n * n) {
    return R::fail(fmt::format("{} counts for {} labels: expected {}", m.counts.size(), n, n * n));
  }
  confusion_scores out;
  std::int64_t trace = 0;
  for (std::size_t i = 0; i < n; ++i) {
    class_scores c;
    c.label = m.labels[i];
    for (std::size_t j = 0; j < n; ++j) {
      const std::int64_t row = m.counts[i * n + j], col = m.counts[j * n + i];
      if (row < 0) return R::fail(fmt::format("negative count at ({}, {})", i, j));
      c.support += row;
      c.predicted += col;
    }
    c.correct = m.counts[i * n + i];
    c.precision = c.predicted ? double(c.correct) / double(c.predicted) : 0.0;
    c.recall = c.support ? double(c.correct) / double(c.support) : 0.0;
    c.f1 = c.precision + c.recall > 0 ? 2 * c.precision * c.recall / (c.precision + c.recall) : 0.0;
    trace += c.correct;
    out.total += c.support;
    out.classes.push_back(std::move(c));
  }
  out.accuracy = out.total ? double(trace) / double(out.total) : 0.0;
  double f1_sum = 0;
  int present = 0;
  for (const auto& c : out.classes) {
    if (c.support + c.predicted == 0) continue;
    f1_sum += c.f1;
    ++present;
  }
  out.macro_f1 = present ? f1_sum / present : 0.0;
  return R::ok(std::move(out));
}

rgb heat_colour(double share) {
  if (!std::isfinite(share)) share = 0;
  share = std::clamp(share, 0.0, 1.0);
  const double pos = share * (blues.size() - 1);
  const auto i = static_cast<std::size_t>(std::min(pos, double(blues.size() - 2)));
  return blend(blues[i + 1], blues[i], pos - double(i));
}

rect confusion_layout::cell_rect(std::size_t truth, std::size_t predicted) const {
  return {matrix.x + static_cast<int>(predicted) * cell, matrix.y + static_cast<int>(truth) * cell,
          cell, cell};
}

namespace {

const std::array<std::string, 4> score_headers = {"precision", "recall", "F1", "support"};

struct confusion_plan {
  confusion_layout layout;
  plot_style st;
  int title_h = 0;
  int row_label_x = 0, row_label_w = 0;
  int col_label_h = 0;
  std::array<int, 4> score_col_x{};
  std::array<int, 4> score_col_w{};
};

result<confusion_plan> make_confusion_plan(const confusion_matrix& m, const plot_options& o) {
  using R = result<confusion_plan>;
  if (std::string e = check_plot_size(o); !e.empty()) return R::fail(e);
  auto sc = score(m);
  if (!sc) return R::fail(sc);
  const std::size_t n = m.labels.size();
  if (n == 0) return R::fail("the confusion matrix has no labels");
  confusion_plan p;
  p.st = make_style(o.width, o.height);
  const auto& st = p.st;
  confusion_layout& L = p.layout;
  const int text_line = detail::line_height(st.text);

  int label_w = 0;
  for (const auto& l : m.labels) label_w = std::max(label_w, detail::text_size(l, st.text).width);
  label_w = std::min(label_w, o.width / 4);
  p.title_h = (m.title.empty() ? 0 : detail::line_height(st.title)) + 2 * st.pad;
  p.row_label_x = st.pad + text_line + st.pad;  // after the rotated "true label"
  p.row_label_w = label_w;
  p.col_label_h = label_w;
  const int matrix_x = p.row_label_x + label_w + st.pad;
  const int matrix_y = p.title_h + text_line + st.pad + p.col_label_h + st.pad;

  int table_w = st.pad * 2;
  for (std::size_t k = 0; k < score_headers.size(); ++k) {
    p.score_col_w[k] = std::max(detail::text_size(score_headers[k], st.small).width,
                                detail::text_size("0.000", st.small).width) +
                       st.pad;
    if (k == 3) {
      std::int64_t most = 0;
      for (const auto& c : sc->classes) most = std::max(most, c.support);
      p.score_col_w[k] = std::max(p.score_col_w[k],
                                  detail::text_size(std::to_string(most), st.small).width + st.pad);
    }
    table_w += p.score_col_w[k];
  }
  const int footer_h = text_line + 2 * st.pad;
  const int avail_w = o.width - matrix_x - table_w - st.pad;
  const int avail_h = o.height - matrix_y - footer_h;
  const int natural = detail::scaled(56, st.ui);
  L.cell = std::min({natural, avail_w / static_cast<int>(n), avail_h / static_cast<int>(n)});
  if (L.cell < 6) {
    return R::fail(fmt::format("{} labels do not fit in {} x {} pixels: make the plot larger", n,
                               o.width, o.height));
  }
  const int side = L.cell * static_cast<int>(n);
  L.matrix = {matrix_x, matrix_y, side, side};
  L.scores = {matrix_x + side + st.pad * 2, matrix_y, table_w - st.pad * 2, side};
  int x = L.scores.x;
  for (std::size_t k = 0; k < score_headers.size(); ++k) {
    p.score_col_x[k] = x;
    x += p.score_col_w[k];
  }
  // Shrink the image to what the matrix needs (the options bound it from above).
  L.width = std::max(min_image_width, L.scores.right() + st.pad);
  L.height = std::max(200, matrix_y + side + footer_h);
  // The title must fit too.
  if (!m.title.empty()) {
    L.width = std::max(L.width,
                       std::min(o.width, detail::text_size(m.title, st.title).width + 2 * st.pad));
  }
  return R::ok(std::move(p));
}

std::string fixed3(double v) {
  return fmt::format("{:.3f}", v);
}

}  // namespace

result<confusion_layout> compute_confusion_layout(const confusion_matrix& matrix,
                                                  const plot_options& options) {
  auto p = make_confusion_plan(matrix, options);
  if (!p) return result<confusion_layout>::fail(p);
  return result<confusion_layout>::ok(std::move(p.value->layout));
}

result<std::string> render_confusion_matrix(const confusion_matrix& m,
                                            const plot_options& options) {
  auto planned = make_confusion_plan(m, options);
  if (!planned) return result<std::string>::fail(planned);
  const confusion_plan& p = *planned;
  const confusion_layout& L = p.layout;
  const auto& st = p.st;
  const auto scores = *score(m);
  const std::size_t n = m.labels.size();
  cv::Mat img(L.height, L.width, CV_8UC3, detail::bgr(background));
  const int text_h = detail::text_size("Ag", st.text).height;
  const int small_h = detail::text_size("Ag", st.small).height;

  if (!m.title.empty()) {
    detail::draw_text(img, detail::fit_text(m.title, st.title, L.width - 2 * st.pad), st.pad,
                      st.pad + detail::text_size("Ag", st.title).height, st.title, text_colour);
  }
  // Axis titles.
  {
    const std::string pred = "predicted label";
    const int w = detail::text_size(pred, st.text).width;
    detail::draw_text(img, pred, std::max(L.matrix.x, L.matrix.centre_x() - w / 2),
                      p.title_h + text_h, st.text, muted_text_colour);
    detail::draw_text_vertical(img, "true label", st.pad + detail::line_height(st.text) / 2,
                               L.matrix.centre_y(), st.text, muted_text_colour, background);
  }
  // Cells.
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t support = scores.classes[i].support;
    for (std::size_t j = 0; j < n; ++j) {
      const std::int64_t count = m.counts[i * n + j];
      const double share = support ? double(count) / double(support) : 0.0;
      const rgb c = heat_colour(share);
      rect cell = L.cell_rect(i, j);
      detail::fill(img, cell, c);
      detail::draw_text_in(img, std::to_string(count), cell, st.small, text_on(c), 2);
    }
  }
  // Thin white grid between cells.
  for (std::size_t k = 1; k < n; ++k) {
    const int off = static_cast<int>(k) * L.cell;
    detail::vline(img, L.matrix.x + off, L.matrix.y, L.matrix.bottom(), background);
    detail::hline(img, L.matrix.x, L.matrix.right(), L.matrix.y + off, background);
  }
  // Row labels (right-aligned) and column labels (vertical, bottom-aligned above the matrix).
  for (std::size_t i = 0; i < n; ++i) {
    std::string text = detail::fit_text(m.labels[i], st.text, p.row_label_w);
    if (L.cell >= text_h + 2) {
      const int w = detail::text_size(text, st.text).width;
      const rect cell = L.cell_rect(i, 0);
      detail::draw_text(img, text, p.row_label_x + p.row_label_w - w,
                        cell.y + (cell.height + text_h) / 2, st.text, text_colour);
      const rect col = L.cell_rect(0, i);
      const int tw = detail::text_size(text, st.text).width;
      detail::draw_text_vertical(img, text, col.centre_x(), L.matrix.y - st.pad - tw / 2 - 2,
                                 st.text, text_colour, background);
    }
  }
  // Scores table.
  if (L.cell >= small_h + 4) {
    for (std::size_t k = 0; k < score_headers.size(); ++k) {
      detail::draw_text(img, score_headers[k], p.score_col_x[k], L.matrix.y - st.pad, st.small,
                        muted_text_colour);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const auto& c = scores.classes[i];
      const rect cell = L.cell_rect(i, 0);
      const int baseline = cell.y + (cell.height + small_h) / 2;
      const std::array<std::string, 4> values = {fixed3(c.precision), fixed3(c.recall),
                                                 fixed3(c.f1), std::to_string(c.support)};
      for (std::size_t k = 0; k < values.size(); ++k) {
        detail::draw_text(img, values[k], p.score_col_x[k], baseline, st.small, text_colour);
      }
    }
  }
  std::string footer = fmt::format("accuracy {:.3f}   macro F1 {:.3f}   N = {}", scores.accuracy,
                                   scores.macro_f1, scores.total);
  detail::draw_text(img, detail::fit_text(footer, st.text, L.width - L.matrix.x - st.pad),
                    L.matrix.x, L.matrix.bottom() + st.pad + text_h, st.text, text_colour);
  return detail::encode_png(img);
}

}  // namespace maherp::timeline
