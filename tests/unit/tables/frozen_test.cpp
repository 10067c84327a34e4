// Frozen files of the tables formats: a hand-written tables JSON and its binary encoding, checked
// field by field against docs/tables.md, so that a writer and reader wrong in the same way fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_json.hpp"
#include "../test_files.hpp"

namespace maherp::tables_test {
namespace {

namespace fs = std::filesystem;

using maherp::test::slurp;

const fs::path frozen_dir = fs::path(MAHERP_SOURCE_DIR) / "tests/unit/tables/frozen";
constexpr double inf = std::numeric_limits<double>::infinity();

// frozen.tables.json, written by hand from docs/tables.md: two labels on one stream, a composite
// of both, one soft rule, two channels (one without unit), one predictor without horizon.
TEST(frozen_tables, hand_written_json_reads_as_documented) {
  const auto r = runtime::load_tables(slurp(frozen_dir / "frozen.tables.json"));
  ASSERT_TRUE(r.value) << r.problems.front().message();
  const runtime::tables& t = *r.value;
  EXPECT_EQ(t.task, "frozen");
  EXPECT_EQ(t.dt, 0.1);
  EXPECT_EQ(t.source_file, "frozen.task");
  ASSERT_EQ(t.channels.size(), 2u);
  EXPECT_EQ(t.channels[0].name, "x");
  EXPECT_EQ(t.channels[0].unit, "m");
  EXPECT_EQ(t.channels[1].name, "angle");
  EXPECT_EQ(t.channels[1].unit, "");  // null: no unit
  ASSERT_EQ(t.streams.size(), 1u);
  EXPECT_EQ(t.streams[0].name, "hand");
  EXPECT_EQ(t.streams[0].labels, (std::vector<int>{0, 1}));
  EXPECT_EQ(t.streams[0].initial, (std::vector<double>{0.25, 0.75}));
  // the 2 × 3 rows, flattened row-major, the last column `end`
  EXPECT_EQ(t.streams[0].transitions, (std::vector<double>{0, 1, 0, 0.5, 0, 0.5}));
  EXPECT_EQ(t.streams[0].end_probability(1), 0.5);
  ASSERT_EQ(t.levels.size(), 2u);
  EXPECT_EQ(t.levels[1].index, 1);
  EXPECT_EQ(t.levels[1].name, "action");
  EXPECT_EQ(t.levels[1].labels, std::vector<int>{2});
  ASSERT_EQ(t.labels.size(), 3u);
  EXPECT_EQ(t.labels[0].stream, 0);
  EXPECT_EQ(t.labels[0].composite, -1);
  EXPECT_EQ(t.labels[2].name, "c");
  EXPECT_EQ(t.labels[2].level, 1);
  EXPECT_EQ(t.labels[2].stream, -1);
  EXPECT_EQ(t.labels[2].composite, 0);
  const auto& b = t.labels[1].duration;
  EXPECT_EQ(b.min, 2);
  EXPECT_EQ(b.max, 4);
  EXPECT_EQ(b.pmf, (std::vector<double>{0.25, 0.75, 0}));
  EXPECT_EQ(b.survival, (std::vector<double>{1, 0.75, 0}));
  EXPECT_EQ(b.hazard, (std::vector<double>{0.25, 1, 1}));
  // the loader derives the logs: natural logs, -infinity for 0
  EXPECT_EQ(b.log_pmf, (std::vector<double>{std::log(0.25), std::log(0.75), -inf}));
  EXPECT_EQ(b.log_survival, (std::vector<double>{0, std::log(0.75), -inf}));
  EXPECT_EQ(b.log_hazard, (std::vector<double>{std::log(0.25), 0, 0}));
  // masks: row-major L × L; a soft rule from a to c (contains)
  EXPECT_EQ(t.admissible.masks,
            (std::vector<std::uint16_t>{387, 387, 8191, 387, 387, 8191, 8191, 8191, 8191}));
  ASSERT_EQ(t.admissible.soft.size(), 1u);
  EXPECT_EQ(t.admissible.soft[0].a, 0);
  EXPECT_EQ(t.admissible.soft[0].b, 2);
  EXPECT_EQ(t.admissible.soft[0].relations, 2048);
  EXPECT_EQ(t.admissible.soft[0].confidence, 0.9);
  ASSERT_EQ(t.composites.size(), 1u);
  const auto& c = t.composites[0];
  EXPECT_EQ(c.label, 2);
  ASSERT_EQ(c.slots.size(), 2u);
  EXPECT_EQ(c.slots[1].name, "y");
  EXPECT_EQ(c.slots[1].labels, std::vector<int>{1});
  EXPECT_EQ(c.relations, (std::vector<std::uint16_t>{64, 2, 256, 64}));
  EXPECT_TRUE(c.closed);
  EXPECT_EQ(c.duration_min, 3);
  EXPECT_EQ(c.duration_max, 4);
  EXPECT_EQ(c.duration_source, runtime::hull_source::within);
  ASSERT_EQ(t.predictors.size(), 1u);
  EXPECT_EQ(t.predictors[0].kind, runtime::predictor_kind::motion);
  EXPECT_EQ(t.predictors[0].path, "models/m.pt");
  EXPECT_EQ(t.predictors[0].written_path, "m.pt");
  EXPECT_EQ(t.predictors[0].labels, (std::vector<int>{0, 1}));
  EXPECT_EQ(t.predictors[0].window, 5);
  EXPECT_EQ(t.predictors[0].horizon, 0);  // null
}

// Reads the documented binary values (little-endian, no padding) one after the other.
struct byte_reader {
  const std::string& bytes;
  std::size_t at = 0;
  template <class T>
  T get() {
    T v{};
    EXPECT_LE(at + sizeof(T), bytes.size());
    if (at + sizeof(T) > bytes.size()) return v;
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = get<std::uint32_t>();
    std::string s = bytes.substr(at, n);
    at += n;
    return s;
  }
  template <class T>
  std::vector<T> array() {
    std::vector<T> out(get<std::uint64_t>());
    for (auto& v : out) v = get<T>();
    return out;
  }
};

// The documented checksum, written here from docs/tables.md ("Checksum").
std::uint64_t documented_checksum(std::string_view payload) {
  constexpr std::uint64_t P1 = 0x9E3779B185EBCA87ull, P2 = 0xC2B2AE3D27D4EB4Full,
                          P3 = 0x165667B19E3779F9ull;
  const auto rotl = [](std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); };
  std::uint64_t v[4] = {P1 + P2, P2, 0, 0 - P1};
  const std::size_t n = (payload.size() + 7) / 8;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t w = 0;
    for (std::size_t k = 0; k < 8 && 8 * i + k < payload.size(); ++k)
      w |= static_cast<std::uint64_t>(static_cast<unsigned char>(payload[8 * i + k])) << (8 * k);
    v[i % 4] = rotl(v[i % 4] + w * P2, 31) * P1;
  }
  std::uint64_t h = rotl(v[0], 1) + rotl(v[1], 7) + rotl(v[2], 12) + rotl(v[3], 18);
  h ^= payload.size();
  h ^= h >> 33;
  h *= P2;
  h ^= h >> 29;
  h *= P3;
  h ^= h >> 32;
  return h;
}

// frozen.tables.bin: the binary encoding of frozen.tables.json, decoded here field by field as
// docs/tables.md lays it out ("Binary encoding"). The reader must read it to the same tables, and
// the writer must write these bytes.
TEST(frozen_tables, frozen_binary_file_has_the_documented_layout) {
  const std::string bytes = slurp(frozen_dir / "frozen.tables.bin");
  ASSERT_GT(bytes.size(), 32u);
  byte_reader r{bytes};
  EXPECT_EQ(bytes.substr(0, 8), "MAHERPTB");
  r.at = 8;
  EXPECT_EQ(r.get<std::uint32_t>(), 1u);  // version
  EXPECT_EQ(r.get<std::uint32_t>(), 0u);  // flags
  const auto size = r.get<std::uint64_t>();
  EXPECT_EQ(size, bytes.size() - 32);
  EXPECT_EQ(r.get<std::uint64_t>(), documented_checksum(std::string_view(bytes).substr(32)));
  ASSERT_EQ(r.at, 32u);

  EXPECT_EQ(r.str(), "frozen");
  EXPECT_EQ(r.get<double>(), 0.1);
  EXPECT_EQ(r.str(), "frozen.task");
  EXPECT_EQ(r.str(), "0123456789abcdef");
  ASSERT_EQ(r.get<std::uint64_t>(), 2u);  // channels
  EXPECT_EQ(r.str(), "x");
  EXPECT_EQ(r.str(), "m");
  EXPECT_EQ(r.str(), "angle");
  EXPECT_EQ(r.str(), "");
  ASSERT_EQ(r.get<std::uint64_t>(), 1u);  // streams
  EXPECT_EQ(r.str(), "hand");
  EXPECT_EQ(r.array<std::int32_t>(), (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(r.array<double>(), (std::vector<double>{0.25, 0.75}));
  EXPECT_EQ(r.array<double>(), (std::vector<double>{0, 1, 0, 0.5, 0, 0.5}));
  ASSERT_EQ(r.get<std::uint64_t>(), 2u);  // levels
  EXPECT_EQ(r.get<std::int32_t>(), 0);
  EXPECT_EQ(r.str(), "movement");
  EXPECT_EQ(r.array<std::int32_t>(), (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(r.get<std::uint64_t>(), 0u);  // no composition rules
  EXPECT_EQ(r.get<std::int32_t>(), 1);
  EXPECT_EQ(r.str(), "action");
  EXPECT_EQ(r.array<std::int32_t>(), (std::vector<std::int32_t>{2}));
  EXPECT_EQ(r.get<std::uint64_t>(), 0u);
  ASSERT_EQ(r.get<std::uint64_t>(), 3u);  // labels
  struct label_fields {
    const char* name;
    int level, stream, composite, min, max;
    std::vector<double> pmf, survival, hazard;
  };
  const label_fields labels[3] = {
      {"a", 0, 0, -1, 1, 2, {0.5, 0.5}, {1, 0.5}, {0.5, 1}},
      {"b", 0, 0, -1, 2, 4, {0.25, 0.75, 0}, {1, 0.75, 0}, {0.25, 1, 1}},
      {"c", 1, -1, 0, 3, 4, {0.5, 0.5}, {1, 0.5}, {0.5, 1}},
  };
  const auto logs = [](const std::vector<double>& v) {
    std::vector<double> out;
    for (double x : v) out.push_back(x > 0 ? std::log(x) : -inf);
    return out;
  };
  for (const auto& l : labels) {
    SCOPED_TRACE(l.name);
    EXPECT_EQ(r.str(), l.name);
    EXPECT_EQ(r.get<std::int32_t>(), l.level);
    EXPECT_EQ(r.get<std::int32_t>(), l.stream);
    EXPECT_EQ(r.get<std::int32_t>(), l.composite);
    EXPECT_EQ(r.get<std::int32_t>(), l.min);
    EXPECT_EQ(r.get<std::int32_t>(), l.max);
    EXPECT_EQ(r.array<double>(), l.pmf);
    EXPECT_EQ(r.array<double>(), l.survival);
    EXPECT_EQ(r.array<double>(), l.hazard);
    EXPECT_EQ(r.array<double>(), logs(l.pmf));
    EXPECT_EQ(r.array<double>(), logs(l.survival));
    EXPECT_EQ(r.array<double>(), logs(l.hazard));
  }
  EXPECT_EQ(r.array<std::uint16_t>(),
            (std::vector<std::uint16_t>{387, 387, 8191, 387, 387, 8191, 8191, 8191, 8191}));
  ASSERT_EQ(r.get<std::uint64_t>(), 1u);  // soft rules
  EXPECT_EQ(r.get<std::int32_t>(), 0);
  EXPECT_EQ(r.get<std::int32_t>(), 2);
  EXPECT_EQ(r.get<std::uint16_t>(), 2048);
  EXPECT_EQ(r.get<double>(), 0.9);
  ASSERT_EQ(r.get<std::uint64_t>(), 1u);  // composites
  EXPECT_EQ(r.str(), "c");
  EXPECT_EQ(r.get<std::int32_t>(), 1);
  EXPECT_EQ(r.get<std::int32_t>(), 2);
  ASSERT_EQ(r.get<std::uint64_t>(), 2u);  // slots
  EXPECT_EQ(r.str(), "x");
  EXPECT_EQ(r.array<std::int32_t>(), std::vector<std::int32_t>{0});
  EXPECT_EQ(r.str(), "y");
  EXPECT_EQ(r.array<std::int32_t>(), std::vector<std::int32_t>{1});
  EXPECT_EQ(r.array<std::uint16_t>(), (std::vector<std::uint16_t>{64, 2, 256, 64}));
  EXPECT_EQ(r.get<std::uint8_t>(), 1);  // closed
  EXPECT_EQ(r.get<std::int32_t>(), 3);
  EXPECT_EQ(r.get<std::int32_t>(), 4);
  EXPECT_EQ(r.get<std::uint8_t>(), 1);  // from: within
  ASSERT_EQ(r.get<std::uint64_t>(), 1u);  // predictors
  EXPECT_EQ(r.get<std::uint8_t>(), 0);    // motion
  EXPECT_EQ(r.str(), "models/m.pt");
  EXPECT_EQ(r.str(), "m.pt");
  EXPECT_EQ(r.array<std::int32_t>(), (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(r.get<std::int32_t>(), 5);
  EXPECT_EQ(r.get<std::int32_t>(), 0);
  EXPECT_EQ(r.at, bytes.size());  // the payload ends after the last predictor

  // The library reads the frozen bytes to the JSON's tables and writes them back unchanged.
  const auto json = runtime::load_tables(slurp(frozen_dir / "frozen.tables.json"));
  ASSERT_TRUE(json.value);
  const auto bin = runtime::load_tables_binary(bytes);
  ASSERT_TRUE(bin.value) << bin.problems.front().message();
  EXPECT_TRUE(*bin.value == *json.value);
  EXPECT_TRUE(runtime::write_tables_binary(*json.value) == bytes);
}

}  // namespace
}  // namespace maherp::tables_test
