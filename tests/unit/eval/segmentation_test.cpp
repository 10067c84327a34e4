// Scores against values computed by hand on small fixed inputs (the arithmetic is in comments).
#include <gtest/gtest.h>

#include <cmath>

#include "maherp/eval/segmentation.hpp"

namespace ev = maherp::eval;

namespace {
// truth: 0 0 0 1 1 2 2 2 2; predicted: 0 0 1 1 1 2 2 0 2.
const std::vector<int> truth_frames{0, 0, 0, 1, 1, 2, 2, 2, 2};
const std::vector<int> predicted_frames{0, 0, 1, 1, 1, 2, 2, 0, 2};
}  // namespace

TEST(segmentation_scores, segments_and_frames) {
  const auto s = ev::segments_of(predicted_frames);
  EXPECT_EQ(s, (std::vector<ev::segment>{{0, 0, 2}, {1, 2, 5}, {2, 5, 7}, {0, 7, 8}, {2, 8, 9}}));
  EXPECT_EQ(ev::frames_of(s, 9), predicted_frames);
  // Background runs form no segment.
  const std::vector<int> with_gap{-1, 3, 3, -1, -1, 4};
  EXPECT_EQ(ev::segments_of(with_gap), (std::vector<ev::segment>{{3, 1, 3}, {4, 5, 6}}));
  EXPECT_EQ(ev::frames_of(ev::segments_of(with_gap), 6), with_gap);
}

TEST(segmentation_scores, frame_accuracy) {
  // Wrong at samples 2 and 7: 7 of 9.
  EXPECT_DOUBLE_EQ(ev::frame_accuracy(truth_frames, predicted_frames), 7.0 / 9.0);
  EXPECT_EQ(ev::frame_accuracy({}, {}), 0.0);
}

TEST(segmentation_scores, levenshtein_and_edit) {
  const std::vector<int> kitten{1, 2, 3, 4, 5, 6}, sitting{7, 2, 3, 4, 2, 6, 8};
  EXPECT_EQ(ev::levenshtein(kitten, sitting), 3u);  // two substitutions, one insertion
  EXPECT_EQ(ev::levenshtein({}, sitting), 7u);
  // Label sequences 0 1 2 (truth) and 0 1 2 0 2: two insertions; 1 - 2 / 5.
  EXPECT_DOUBLE_EQ(ev::edit_score(ev::segments_of(truth_frames), ev::segments_of(predicted_frames)),
                   0.6);
  EXPECT_EQ(ev::edit_score({}, {}), 1.0);
  // Segments that start together are ordered by end and label, not by their order in the input.
  const std::vector<ev::segment> a{{4, 0, 5}, {3, 0, 5}, {1, 5, 6}}, b{{3, 0, 5}, {4, 0, 5}, {1, 5, 6}};
  EXPECT_EQ(ev::edit_score(a, b), 1.0);
}

TEST(segmentation_scores, f1_at_overlap_thresholds) {
  const auto y = ev::segments_of(truth_frames), p = ev::segments_of(predicted_frames);
  // IoUs with the best truth segment of the same label: [0,2) 2/3, [2,5) 2/3, [5,7) 2/4,
  // [7,8) 0 (label 0's truth is [0,3)), [8,9) 1/4 (but [5,9) is matched already).
  // At 0.1, 0.25 and 0.5: TP 3, FP 2, FN 0 -> P 0.6, R 1, F1 0.75.
  for (double k : {0.10, 0.25, 0.50}) EXPECT_DOUBLE_EQ(ev::f1_at(y, p, k), 0.75) << k;
  // At 0.6: TP 2, FP 3, FN 1 -> P 0.4, R 2/3, F1 0.5.
  const auto c = ev::match_segments(y, p, 0.6);
  EXPECT_EQ(c.true_positives, 2u);
  EXPECT_EQ(c.false_positives, 3u);
  EXPECT_EQ(c.false_negatives, 1u);
  EXPECT_DOUBLE_EQ(ev::f1_at(y, p, 0.6), 0.5);
  EXPECT_EQ(ev::f1_at(y, p, 0.75), 0.0);
}

TEST(segmentation_scores, tracks_per_level) {
  namespace rt = maherp::runtime;
  auto iv = [](std::string label, int level, std::optional<std::string> stream, std::int64_t s,
               std::int64_t e) { return rt::interval{label, level, stream, s, e, 1.0}; };
  rt::track truth{"truth",
                  {iv("a", 0, "h", 0, 3), iv("b", 0, "h", 3, 5), iv("c", 0, "h", 5, 9),
                   iv("x", 0, "e", 0, 9), iv("K", 1, std::nullopt, 0, 5)}};
  rt::track predicted{"inferred",
                      {iv("a", 0, "h", 0, 2), iv("b", 0, "h", 2, 5), iv("c", 0, "h", 5, 9),
                       iv("x", 0, "e", 0, 4), iv("y", 0, "e", 4, 9),
                       iv("K", 1, std::nullopt, 1, 6)}};
  const auto s = ev::score_tracks(truth, predicted, 9);
  ASSERT_EQ(s.size(), 2u);
  // Level 0: h right at 8 of 9 samples, e at 4 of 9 -> 12/18; edit h 1, e 1 - 1/2 -> mean 0.75.
  EXPECT_EQ(s[0].level, 0);
  EXPECT_DOUBLE_EQ(s[0].frame_accuracy, 12.0 / 18.0);
  EXPECT_DOUBLE_EQ(s[0].edit, 0.75);
  // F1@50: h's three match (IoU 2/3, 2/3, 1); e's x has IoU 4/9 < 0.5, y has no truth:
  // TP 3, FP 2, FN 1 -> P 0.6, R 0.75, F1 2/3. F1@10: x matches too: TP 4, FP 1 -> 8/9.
  EXPECT_DOUBLE_EQ(s[0].f1_50, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s[0].f1_10, 8.0 / 9.0);
  EXPECT_EQ(s[0].truth_segments, 4u);
  EXPECT_EQ(s[0].predicted_segments, 5u);
  // Level 1: K on [0,5) against [1,6): frames differ at samples 0 and 5 -> 7/9; IoU 4/6.
  EXPECT_EQ(s[1].level, 1);
  EXPECT_DOUBLE_EQ(s[1].frame_accuracy, 7.0 / 9.0);
  EXPECT_DOUBLE_EQ(s[1].edit, 1.0);
  EXPECT_DOUBLE_EQ(s[1].f1_50, 1.0);
}

TEST(classification_scores, confusion_precision_recall_f1) {
  const std::vector<int> y{0, 0, 1, 1, 2, 2, 2}, p{0, 1, 1, 1, 2, 0, 2};
  const auto m = ev::confusion(y, p, 3);
  EXPECT_EQ(m.at(0, 0), 1u);
  EXPECT_EQ(m.at(0, 1), 1u);
  EXPECT_EQ(m.at(1, 1), 2u);
  EXPECT_EQ(m.at(2, 0), 1u);
  EXPECT_EQ(m.at(2, 2), 2u);
  const auto c = ev::per_class(m);
  // Class 0: predicted twice, once right; support 2 -> P 0.5, R 0.5, F1 0.5.
  EXPECT_DOUBLE_EQ(c[0].precision, 0.5);
  EXPECT_DOUBLE_EQ(c[0].recall, 0.5);
  // Class 1: predicted 3 times, twice right; support 2 -> P 2/3, R 1, F1 0.8.
  EXPECT_DOUBLE_EQ(c[1].precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c[1].recall, 1.0);
  EXPECT_NEAR(c[1].f1, 0.8, 1e-15);
  // Class 2: P 1, R 2/3, F1 0.8. Macro F1 (0.5 + 0.8 + 0.8) / 3 = 0.7.
  EXPECT_NEAR(c[2].f1, 0.8, 1e-15);
  EXPECT_EQ(c[2].support, 3u);
  EXPECT_NEAR(ev::macro_f1(m), 0.7, 1e-15);
  // A class never true nor predicted does not count in the macro mean.
  EXPECT_NEAR(ev::macro_f1(ev::confusion(y, p, 5)), 0.7, 1e-15);
}
