// Scores of a recognised segmentation against a truth, as the action-segmentation literature
// reports them (frame accuracy, segmental edit score, F1@k), and classification scores
// (confusion matrix, precision, recall, F1, macro F1, Pearson correlation, RMSE).
//
// Every score is a fraction in [0, 1] (multiply by 100 for the usual percentages); docs/filter.md
// ("Scores") gives the definitions.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "maherp/runtime/intervals.hpp"

namespace maherp::eval {

// A labelled half-open range of samples [start, end).
struct segment {
  int label = 0;
  std::int64_t start = 0;
  std::int64_t end = 0;
  friend bool operator==(const segment&, const segment&) = default;
};

// The maximal runs of equal labels of per-sample labels; samples labelled `background` (e.g. -1
// for "no label") form no segment.
std::vector<segment> segments_of(std::span<const int> frames, int background = -1);

// Per-sample labels over [0, samples) from segments (later segments overwrite earlier ones where
// they overlap); `background` where none covers a sample.
std::vector<int> frames_of(std::span<const segment> segments, std::int64_t samples,
                           int background = -1);

// The fraction of samples whose labels agree; the spans must have the same length (0 for none).
double frame_accuracy(std::span<const int> truth, std::span<const int> predicted);

// Levenshtein distance between two label sequences (unit costs for insert, delete, substitute).
std::size_t levenshtein(std::span<const int> a, std::span<const int> b);

// Segmental edit score (Lea et al. 2016, as computed by MS-TCN): 1 - lev(P, Y) / max(|P|, |Y|)
// over the label sequences of the segments in (start, end, label) order; 1 when both are empty.
double edit_score(std::span<const segment> truth, std::span<const segment> predicted);

struct match_counts {
  std::size_t true_positives = 0, false_positives = 0, false_negatives = 0;
  match_counts& operator+=(const match_counts& o) {
    true_positives += o.true_positives;
    false_positives += o.false_positives;
    false_negatives += o.false_negatives;
    return *this;
  }
};

// Greedy segment matching at an IoU threshold (MS-TCN's F1@k): each predicted segment in start
// order is matched to the truth segment of the same label with the largest IoU (the first such in
// start order on ties); a true positive when that IoU >= threshold and that truth segment is not
// matched yet, else a false positive; unmatched truth segments are false negatives.
match_counts match_segments(std::span<const segment> truth, std::span<const segment> predicted,
                            double iou_threshold);
// F1 = 2 P R / (P + R) of the counts; 0 when there is no true positive.
double f1_of(const match_counts& c);
double f1_at(std::span<const segment> truth, std::span<const segment> predicted,
             double iou_threshold);

// The scores of one level (level 0: every stream's segments, matched within their stream).
struct level_scores {
  int level = 0;
  double frame_accuracy = 0;  // level 0: over (stream, sample) pairs; else over samples
  double edit = 0;            // level 0: mean over streams
  double f1_10 = 0, f1_25 = 0, f1_50 = 0;  // counts pooled over streams
  std::size_t truth_segments = 0, predicted_segments = 0;
};

// Scores of a predicted track against a truth track over samples [0, samples): one entry per level
// present in either. Level-0 intervals are grouped by stream; composite intervals of one level
// are taken together (frames: the latest-starting instance covering a sample; no instance =
// background). Intervals are clipped to [0, samples).
std::vector<level_scores> score_tracks(const runtime::track& truth,
                                       const runtime::track& predicted, std::int64_t samples);

// ---- Classification --------------------------------------------------------------------------

// counts[i * classes + j]: samples of true class i predicted as j. Labels outside [0, classes)
// are ignored.
struct confusion_matrix {
  std::size_t classes = 0;
  std::vector<std::size_t> counts;
  std::size_t at(std::size_t truth, std::size_t predicted) const {
    return counts[truth * classes + predicted];
  }
};
confusion_matrix confusion(std::span<const int> truth, std::span<const int> predicted,
                           std::size_t classes);

struct class_scores {
  double precision = 0, recall = 0, f1 = 0;  // 0 where undefined (no prediction / no support)
  std::size_t support = 0;                   // true samples of the class
};
std::vector<class_scores> per_class(const confusion_matrix& m);
// Mean of the per-class F1 over the classes with support or predictions.
double macro_f1(const confusion_matrix& m);

// Pearson's correlation and the RMSE are maherp/runtime/statistics.hpp's.

}  // namespace maherp::eval
