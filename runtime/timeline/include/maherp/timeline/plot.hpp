// Small evaluation plots on the chart code: line plots with several series, and a confusion
// matrix heat map with per-class precision, recall and F1.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "maherp/timeline/common.hpp"

namespace maherp::timeline {

struct plot_options {
  int width = 900;
  int height = 560;
};

// ---- Line plots ------------------------------------------------------------------------------

struct series {
  std::string name;
  std::vector<double> x, y;  // same length; a non-finite point breaks the line
  std::optional<rgb> colour;  // default label_colour(index of the series)
};

struct line_plot {
  std::string title, x_label, y_label;
  std::vector<series> lines;  // colour i is label_colour(i)
  // Axis ranges; by default the data's, extended to nice tick values.
  std::optional<double> x_min, x_max, y_min, y_max;
};

struct plot_layout {
  int width = 0, height = 0;
  rect plot;  // the data area
  rect legend;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  std::vector<tick> x_ticks;  // position = column
  std::vector<tick> y_ticks;  // position = row

  double x_of(double x) const;
  double y_of(double y) const;
};

// Fails on a bad size, series whose x and y differ in length, or an empty range.
result<plot_layout> compute_line_plot_layout(const line_plot& plot,
                                             const plot_options& options = {});
result<std::string> render_line_plot(const line_plot& plot, const plot_options& options = {});

// ---- Confusion matrix ------------------------------------------------------------------------

struct confusion_matrix {
  std::string title;
  std::vector<std::string> labels;
  std::vector<std::int64_t> counts;  // row-major: counts[truth * n + predicted], all >= 0
};

struct class_scores {
  std::string label;
  std::int64_t support = 0;    // row sum: how often the label is true
  std::int64_t predicted = 0;  // column sum
  std::int64_t correct = 0;    // diagonal
  // correct / predicted, correct / support and their harmonic mean; 0 where undefined.
  double precision = 0, recall = 0, f1 = 0;
};

struct confusion_scores {
  std::vector<class_scores> classes;
  std::int64_t total = 0;
  double accuracy = 0;  // trace / total
  double macro_f1 = 0;  // mean F1 over classes with support or predictions
};

// Fails when counts is not labels² long or holds a negative count.
result<confusion_scores> score(const confusion_matrix& matrix);

struct confusion_layout {
  int width = 0, height = 0;
  rect matrix;   // the n × n cells
  int cell = 0;  // side of a cell
  rect scores;   // the precision / recall / F1 table right of the matrix

  // Cell of (truth row, predicted column).
  rect cell_rect(std::size_t truth, std::size_t predicted) const;
};

// The size adapts to the number of labels; options.width/height bound it from above.
result<confusion_layout> compute_confusion_layout(const confusion_matrix& matrix,
                                                  const plot_options& options = {});
// Cells coloured by the row-normalised count (the share of the true label predicted as each
// label) on a white-to-blue ramp, each with its count.
result<std::string> render_confusion_matrix(const confusion_matrix& matrix,
                                            const plot_options& options = {});

// The heat map colour of a row share in [0, 1] (white → dark blue, ColorBrewer Blues).
rgb heat_colour(double share);

}  // namespace maherp::timeline
