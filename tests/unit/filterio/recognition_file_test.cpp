// What `maherp filter` writes: the tracks and belief blocks of run_recognition, on a small model
// with evidence that leaves no doubt, and rows that are distributions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "maherp/runtime/recognition_file.hpp"
#include "small_tables.hpp"

namespace rt = maherp::runtime;
using namespace maherp::filterio_test;

namespace {

// hand: a, b (2 to 4 samples) alternating; eye: x, y (1 to 2 samples).
rt::tables small() {
  return make_tables({"hand", "eye"},
                     {{"a", 0, 2, {0.3, 0.4, 0.3}},
                      {"b", 0, 2, {0.3, 0.4, 0.3}},
                      {"x", 1, 1, {0.5, 0.5}},
                      {"y", 1, 1, {0.5, 0.5}}},
                     {{0.5, 0.5}, {0.5, 0.5}}, {{0.2, 0.8, 0.0, 0.8, 0.2, 0.0}, {0.5, 0.5, 0.0, 0.5, 0.5, 0.0}});
}

}  // namespace

TEST(recognition_file, tracks_and_blocks_of_noise_free_evidence) {
  const auto t = small();
  rt::sample_result truth;
  truth.intervals = {{0, 0, 0, 0, 3, {}}, {1, 0, 0, 3, 6, {}}, {0, 0, 0, 6, 10, {}},
                     {2, 0, 1, 0, 2, {}}, {3, 0, 1, 2, 4, {}}, {2, 0, 1, 4, 5, {}},
                     {3, 0, 1, 5, 7, {}}, {2, 0, 1, 7, 9, {}}, {3, 0, 1, 9, 10, {}}};
  const auto e = rt::synthetic_evidence(t, truth, 10, {30.0, 0.0}, 1);
  rt::recognition_options o;
  o.horizon = 4;
  const auto r = rt::run_recognition(t, e, o);
  ASSERT_EQ(r.file.tracks.size(), 2u);
  EXPECT_EQ(r.file.tracks[0].name, "inferred");
  EXPECT_EQ(r.file.tracks[1].name, "predicted");
  // The MAP segmentation is the truth (the evidence favours it by e^30 per sample).
  std::vector<std::tuple<std::string, std::string, std::int64_t, std::int64_t>> got, want;
  for (const auto& iv : r.file.tracks[0].intervals)
    if (iv.level == 0) got.emplace_back(iv.label, iv.stream.value_or(""), iv.start, iv.end);
  for (const auto& x : truth.intervals)
    want.emplace_back(t.labels[x.label].name, t.streams[x.stream].name, x.start, x.end);
  std::sort(got.begin(), got.end());
  std::sort(want.begin(), want.end());
  EXPECT_EQ(got, want);
  // Predicted intervals lie after the last sample.
  for (const auto& iv : r.file.tracks[1].intervals) EXPECT_GE(iv.start, 10);
  // One block per stream, with "(ended)", ten rows that are distributions.
  ASSERT_EQ(r.file.belief_sets.size(), 2u);
  EXPECT_EQ(r.file.belief_sets[0].stream, std::optional<std::string>("hand"));
  EXPECT_EQ(r.file.belief_sets[0].labels, (std::vector<std::string>{"a", "b", "(ended)"}));
  EXPECT_EQ(r.file.belief_sets[1].labels, (std::vector<std::string>{"x", "y", "(ended)"}));
  for (const auto& b : r.file.belief_sets) {
    ASSERT_EQ(b.rows(), 10u);
    for (std::size_t row = 0; row < b.rows(); ++row) {
      double sum = 0;
      for (std::size_t c = 0; c < b.labels.size(); ++c) {
        ASSERT_TRUE(std::isfinite(b.at(row, c)));
        sum += b.at(row, c);
      }
      EXPECT_NEAR(sum, 1.0, 1e-9);
    }
  }
  // The filtered belief at sample 4 is the truth there (hand b, eye x).
  EXPECT_GT(r.file.belief_sets[0].at(4, 1), 0.99);
  EXPECT_GT(r.file.belief_sets[1].at(4, 0), 0.99);
  EXPECT_TRUE(rt::validate_intervals(r.file).empty());
  EXPECT_NE(rt::write_intervals(r.file).find("\"version\": 2"), std::string::npos);
}

TEST(recognition_file, impossible_evidence_never_writes_nan) {
  const auto t = small();
  rt::evidence_table e;
  e.label_count = 4;
  e.values.assign(6 * 4, 0.0);
  for (double& v : e.values) v = -std::numeric_limits<double>::infinity();  // nothing possible
  const auto r = rt::run_recognition(t, e, {});
  EXPECT_EQ(r.contradictions.size(), 6u);  // every sample: the filter restarted each time
  for (const auto& b : r.file.belief_sets)
    for (double v : b.values) ASSERT_TRUE(std::isfinite(v));
  EXPECT_TRUE(rt::validate_intervals(r.file).empty());
}

TEST(recognition_file, contradictions_are_located_notes_in_the_written_file) {
  const auto t = small();
  rt::sample_result truth;
  truth.intervals = {{0, 0, 0, 0, 3, {}}, {1, 0, 0, 3, 6, {}}, {2, 0, 1, 0, 2, {}},
                     {3, 0, 1, 2, 4, {}}, {2, 0, 1, 4, 6, {}}};
  auto e = rt::synthetic_evidence(t, truth, 6, {2.0, 0.5}, 3);
  // Sample 3: both labels of `eye` impossible (no stream can end in `small`).
  e.row(3)[2] = e.row(3)[3] = -std::numeric_limits<double>::infinity();
  for (auto mode : {rt::filter_mode::exact, rt::filter_mode::factorised}) {
    rt::recognition_options o;
    o.filter.mode = mode;
    const auto r = rt::run_recognition(t, e, o);
    ASSERT_EQ(r.contradictions, (std::vector<std::int64_t>{3}));
    ASSERT_EQ(r.contradiction_notes.size(), 1u);
    EXPECT_EQ(r.contradiction_notes[0].sample, 3);
    EXPECT_EQ(r.contradiction_notes[0].stream, 1);
    const std::string text = rt::write_recognition(t, r.file, r.contradiction_notes);
    EXPECT_NE(text.find("\"x-contradictions\": [\n    {\"sample\": 3, \"stream\": \"eye\", "
                        "\"note\": \"the evidence of this stream contradicts the model"),
              std::string::npos)
        << text.substr(text.size() - 400);
    // Still an intervals file, the same one (readers ignore x- fields).
    const auto back = rt::parse_intervals(text);
    ASSERT_TRUE(back.value) << (back.problems.empty() ? "" : back.problems[0].reason);
    EXPECT_EQ(*back.value, r.file);
    // Without contradictions the text is write_intervals'.
    EXPECT_EQ(rt::write_recognition(t, r.file, {}), rt::write_intervals(r.file));
  }
}

TEST(recognition_file, fixed_lag_track_holds_the_map_label_lag_samples_later) {
  const auto t = small();
  rt::sample_result truth;
  truth.intervals = {{0, 0, 0, 0, 3, {}}, {1, 0, 0, 3, 6, {}}, {0, 0, 0, 6, 10, {}},
                     {2, 0, 1, 0, 2, {}}, {3, 0, 1, 2, 4, {}}, {2, 0, 1, 4, 5, {}},
                     {3, 0, 1, 5, 7, {}}, {2, 0, 1, 7, 9, {}}, {3, 0, 1, 9, 10, {}}};
  const auto e = rt::synthetic_evidence(t, truth, 10, {0.5, 1.0}, 7);  // noisy: lag matters
  const int lag = 2;
  rt::recognition_options o;
  o.filter.mode = rt::filter_mode::factorised;
  o.filter.lag = lag;
  const auto r = rt::run_recognition(t, e, o);
  const auto it = std::find_if(r.file.tracks.begin(), r.file.tracks.end(),
                               [](const rt::track& k) { return k.name == "fixed-lag"; });
  ASSERT_NE(it, r.file.tracks.end());
  EXPECT_EQ(r.fixed_lag_count, it->intervals.size());
  EXPECT_TRUE(rt::validate_intervals(r.file).empty());
  // Reference: for each sample u, the off-line MAP segmentation of the first u + lag + 1 samples.
  for (std::int64_t u = 0; u + lag < 10; ++u) {
    rt::filter_options fo;
    fo.mode = rt::filter_mode::factorised;
    rt::filter g(t, fo);
    for (std::int64_t k = 0; k <= u + lag; ++k) g.step(e.row(k));
    for (std::size_t s = 0; s < 2; ++s) {
      std::string want;
      for (const auto& x : rt::map_segmentation(g, false))
        if (x.level == 0 && x.stream == static_cast<int>(s) && x.start <= u && u < x.end)
          want = t.labels[static_cast<std::size_t>(x.label)].name;
      std::string got;
      for (const auto& iv : it->intervals)
        if (iv.stream == t.streams[s].name && iv.start <= u && u < iv.end) got = iv.label;
      EXPECT_EQ(got, want) << "sample " << u << " stream " << s;
    }
  }
  // Nothing for the last lag samples.
  for (const auto& iv : it->intervals) EXPECT_LE(iv.end, 10 - lag);
  // Confidence: the mean over the run of P(its label at u | X_0:u+lag), here against the
  // off-line smoothing of each prefix (no cross-stream rules: the factorised streams are exact).
  int runs = 0;
  for (const auto& iv : it->intervals) {
    const std::size_t s = iv.stream == t.streams[0].name ? 0 : 1;
    const auto& labels = t.streams[s].labels;
    std::size_t pos = 0;
    while (t.labels[static_cast<std::size_t>(labels[pos])].name != iv.label) ++pos;
    double sum = 0;
    for (std::int64_t u = iv.start; u < iv.end; ++u) {
      rt::filter_options fo;
      fo.mode = rt::filter_mode::factorised;
      rt::filter g(t, fo);
      for (std::int64_t k = 0; k <= u + lag; ++k) g.step(e.row(k));
      const auto sm = rt::smooth(g);
      sum += sm.streams[s][static_cast<std::size_t>(u) * (labels.size() + 1) + pos];
    }
    EXPECT_NEAR(iv.confidence, sum / static_cast<double>(iv.end - iv.start), 1e-9)
        << iv.label << " [" << iv.start << ", " << iv.end << ")";
    ++runs;
  }
  EXPECT_GT(runs, 2);
}
