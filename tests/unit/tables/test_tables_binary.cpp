// The tables' binary encoding: round trips, determinism, the checksum as documented, and one
// rejection per reader rule (header, truncation, counts, enums, trailing bytes, semantics, logs).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "../../../bench/synthetic_task.hpp"
#include "../test_files.hpp"
#include "helpers.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_encoding.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::tables_test {
namespace {

namespace fs = std::filesystem;
using runtime::load_tables_binary;
using runtime::write_tables_binary;

// Two labels on one stream and a composite of both: a file of a few hundred bytes.
const char* tiny_task = R"(task tiny {
  sampling 10 Hz;
  streams hand;
  level 0 movement {
    label a on hand duration uniform(0.1 s, 0.3 s);
    label b on hand duration uniform(0.1 s, 0.2 s);
  }
  level 1 action {
    composite c { x: a; y: b; x meets y; }
  }
  transitions on hand { initial : a 1; a -> b 1; b -> end 1; }
}
)";

// One label whose pmf has zeros inside its support (uniform mass ends before the `within` bound).
const char* zero_mass_task = R"(task zero_mass {
  sampling 10 Hz;
  level 0 movement {
    label a duration uniform(0.1 s, 0.3 s) within [0.1 s, 0.5 s];
  }
  transitions { initial : a 1; a -> end 1; }
}
)";

using maherp::test::slurp;

template <class T>
void put(std::string& bytes, std::size_t at, T v) {
  ASSERT_LE(at + sizeof(T), bytes.size());
  std::memcpy(bytes.data() + at, &v, sizeof(T));
}
template <class T>
T get(const std::string& bytes, std::size_t at) {
  T v{};
  std::memcpy(&v, bytes.data() + at, sizeof(T));
  return v;
}

// Makes the header agree with whatever the payload now is: its size and its checksum.
void fix_header(std::string& bytes) {
  const std::string_view payload =
      std::string_view(bytes).substr(runtime::tables_binary_header_size);
  put<std::uint64_t>(bytes, 16, payload.size());
  put<std::uint64_t>(bytes, 24, runtime::tables_binary_checksum(payload));
}

runtime::problem problem_of(const std::string& bytes) {
  auto r = load_tables_binary(bytes);
  EXPECT_FALSE(r.value.has_value());
  if (r.problems.empty()) return {"(none)", "(accepted)"};
  return r.problems.front();
}

// The documented checksum, word by word, written from docs/tables.md without the four-lane
// unrolling of the library.
std::uint64_t checksum_as_documented(std::string_view payload) {
  const std::uint64_t p1 = 0x9E3779B185EBCA87ull, p2 = 0xC2B2AE3D27D4EB4Full,
                      p3 = 0x165667B19E3779F9ull;
  std::uint64_t lane[4] = {p1 + p2, p2, 0, 0 - p1};
  const std::size_t words = (payload.size() + 7) / 8;
  for (std::size_t i = 0; i < words; ++i) {
    std::uint64_t w = 0;
    for (std::size_t b = 0; b < 8 && 8 * i + b < payload.size(); ++b)
      w |= std::uint64_t{static_cast<unsigned char>(payload[8 * i + b])} << (8 * b);
    std::uint64_t& v = lane[i % 4];
    v = std::rotl(v + w * p2, 31) * p1;
  }
  std::uint64_t h = std::rotl(lane[0], 1) + std::rotl(lane[1], 7) + std::rotl(lane[2], 12) +
                    std::rotl(lane[3], 18);
  h ^= payload.size();
  h ^= h >> 33;
  h *= p2;
  h ^= h >> 29;
  h *= p3;
  h ^= h >> 32;
  return h;
}

TEST(tables_binary, every_bundled_task_round_trips_to_equal_tables_and_bytes) {
  const fs::path root = MAHERP_SOURCE_DIR;
  int tasks = 0;
  for (const auto& e : fs::directory_iterator(root / "tasks")) {
    if (e.path().extension() != ".task") continue;
    SCOPED_TRACE(e.path().string());
    auto c = compile_text(slurp(e.path()), e.path().string(), e.path().parent_path().string());
    ASSERT_TRUE(c.tables) << c.codes();
    const std::string bytes = write_tables_binary(*c.tables);
    auto back = load_tables_binary(bytes);
    ASSERT_TRUE(back.value) << back.problems.front().message();
    EXPECT_TRUE(back.problems.empty());
    EXPECT_TRUE(*back.value == *c.tables);
    // Canonical: what was read writes back to the same bytes, and JSON gives equal tables too.
    EXPECT_EQ(write_tables_binary(*back.value), bytes);
    auto json = runtime::load_tables(runtime::write_tables(*c.tables));
    ASSERT_TRUE(json.value);
    EXPECT_TRUE(*json.value == *back.value);
    ++tasks;
  }
  EXPECT_GE(tasks, 4);
}

TEST(tables_binary, the_synthetic_task_round_trips) {
  auto t = tables_of(bench::synthetic_task(200, 40));
  ASSERT_EQ(t.labels.size(), 240u);
  const std::string bytes = write_tables_binary(t);
  auto back = load_tables_binary(bytes);
  ASSERT_TRUE(back.value) << back.problems.front().message();
  EXPECT_TRUE(*back.value == t);
  // Far smaller than the JSON text, which spells every number out.
  EXPECT_LT(bytes.size(), runtime::write_tables(t).size());
}

// --format and Python's format=: both names round-trip and give the encoder of that name.
TEST(tables_encoding, every_name_round_trips_and_selects_its_encoder) {
  ASSERT_EQ(runtime::tables_encoding_names.size(), 2u);
  for (std::string_view name : {"json", "binary"}) {
    auto f = runtime::parse_tables_encoding(name);
    ASSERT_TRUE(f) << name;
    EXPECT_EQ(runtime::tables_encoding_name(*f), name);
  }
  EXPECT_EQ(runtime::tables_encoding_choices, "json or binary");
  for (std::string_view bad : {"", "JSON", "bin", "msgpack"})
    EXPECT_FALSE(runtime::parse_tables_encoding(bad)) << bad;
  const auto t = tables_of(handover_task);
  EXPECT_EQ(runtime::encode_tables(t, runtime::tables_encoding::json), runtime::write_tables(t));
  EXPECT_EQ(runtime::encode_tables(t, runtime::tables_encoding::binary), write_tables_binary(t));
}

TEST(tables_binary, output_is_deterministic) {
  const auto t = tables_of(handover_task);
  const std::string a = write_tables_binary(t), b = write_tables_binary(t);
  EXPECT_EQ(a, b);
  EXPECT_EQ(write_tables_binary(tables_of(handover_task)), a);
  // A change anywhere changes the bytes.
  auto u = t;
  u.labels[0].duration.pmf[0] = std::nextafter(u.labels[0].duration.pmf[0], 1.0);
  EXPECT_NE(write_tables_binary(u), a);
}

TEST(tables_binary, header_is_as_documented) {
  const std::string bytes = write_tables_binary(tables_of(handover_task));
  ASSERT_GT(bytes.size(), runtime::tables_binary_header_size);
  EXPECT_EQ(bytes.substr(0, 8), "MAHERPTB");
  EXPECT_EQ(get<std::uint32_t>(bytes, 8), 1u);
  EXPECT_EQ(get<std::uint32_t>(bytes, 12), 0u);
  EXPECT_EQ(get<std::uint64_t>(bytes, 16), bytes.size() - 32);
  EXPECT_EQ(get<std::uint64_t>(bytes, 24),
            checksum_as_documented(std::string_view(bytes).substr(32)));
  // The payload begins with the task's name as u32 length + bytes.
  EXPECT_EQ(get<std::uint32_t>(bytes, 32), 8u);
  EXPECT_EQ(bytes.substr(36, 8), "handover");
  EXPECT_TRUE(runtime::is_tables_binary(bytes));
  EXPECT_FALSE(runtime::is_tables_binary(runtime::write_tables(tables_of(handover_task))));
}

TEST(tables_binary, checksum_matches_the_documented_formula_for_every_length) {
  std::string payload;
  std::uint64_t x = 0x243F6A8885A308D3ull;
  for (int n = 0; n <= 130; ++n) {
    EXPECT_EQ(runtime::tables_binary_checksum(payload), checksum_as_documented(payload)) << n;
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    payload += static_cast<char>(x >> 56);
  }
  // The length takes part: zero bytes are not invisible.
  EXPECT_NE(runtime::tables_binary_checksum(std::string(8, '\0')),
            runtime::tables_binary_checksum(std::string(16, '\0')));
}

TEST(tables_binary, rejects_what_is_not_a_binary_tables_file) {
  std::string bytes = write_tables_binary(tables_of(tiny_task));
  for (std::string bad :
       {std::string(""), std::string("{\"format\": 1}"), std::string("MAHERPTX")}) {
    auto p = problem_of(bad);
    EXPECT_EQ(p.location, "");
    EXPECT_NE(p.reason.find("not a maherp binary tables file"), std::string::npos) << p.reason;
  }
  bytes[3] = 'X';
  EXPECT_NE(problem_of(bytes).reason.find("not a maherp binary tables file"), std::string::npos);
}

TEST(tables_binary, rejects_an_unsupported_version_and_unknown_flags) {
  std::string bytes = write_tables_binary(tables_of(tiny_task));
  std::string v2 = bytes;
  put<std::uint32_t>(v2, 8, 2);
  EXPECT_EQ(problem_of(v2).reason,
            "binary encoding version 2 is not supported (this build reads 1)");
  std::string flagged = bytes;
  put<std::uint32_t>(flagged, 12, 4);
  EXPECT_NE(problem_of(flagged).reason.find("flags"), std::string::npos);
}

TEST(tables_binary, every_truncation_is_a_problem) {
  const std::string bytes = write_tables_binary(tables_of(tiny_task));
  ASSERT_LT(bytes.size(), 4096u);
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE(n);
    const std::string cut = bytes.substr(0, n);
    auto r = load_tables_binary(cut);
    ASSERT_FALSE(r.value);
    ASSERT_FALSE(r.problems.empty());
    EXPECT_FALSE(r.problems.front().reason.empty());
    // The same cut with a header that agrees with it: the reader finds the field it ends in.
    if (n >= runtime::tables_binary_header_size) {
      std::string fixed = cut;
      fix_header(fixed);
      auto f = load_tables_binary(fixed);
      ASSERT_FALSE(f.value);
      EXPECT_NE(f.problems.front().reason.find("file ends inside"), std::string::npos)
          << f.problems.front().message();
      EXPECT_FALSE(f.problems.front().location.empty());
    }
  }
  // A cut inside the header proper, and one inside the payload with the header as written.
  EXPECT_NE(problem_of(bytes.substr(0, 20)).reason.find("file ends inside the header"),
            std::string::npos);
  EXPECT_NE(
      problem_of(bytes.substr(0, bytes.size() - 1)).reason.find("file ends inside the payload"),
      std::string::npos);
}

TEST(tables_binary, a_cut_or_a_bad_count_names_the_field) {
  const auto t = tables_of(tiny_task);
  const std::string bytes = write_tables_binary(t);
  // The payload ends with the predictors count: cut it in half.
  std::string cut = bytes.substr(0, bytes.size() - 4);
  fix_header(cut);
  auto p = problem_of(cut);
  EXPECT_EQ(p.location, "/predictors");
  EXPECT_EQ(p.reason, fmt::format("file ends inside this field (byte {} of {})", bytes.size() - 8,
                                  bytes.size() - 4));
  // Label 0's pmf count sits right before its first value: make it more than the file holds.
  const double p0 = t.labels[0].duration.pmf[0];
  std::string needle(8, '\0');
  std::memcpy(needle.data(), &p0, 8);
  const std::size_t at = bytes.find(needle);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(get<std::uint64_t>(bytes, at - 8), t.labels[0].duration.size());
  std::string bad = bytes;
  put<std::uint64_t>(bad, at - 8, 90000);
  fix_header(bad);
  p = problem_of(bad);
  EXPECT_EQ(p.location, "/labels/0/duration/pmf");
  EXPECT_EQ(p.reason.find("file ends inside this field: 90000 entries"), 0u) << p.reason;
  // Beyond the support limit.
  put<std::uint64_t>(bad, at - 8, 100001);
  fix_header(bad);
  p = problem_of(bad);
  EXPECT_EQ(p.location, "/labels/0/duration/pmf");
  EXPECT_NE(p.reason.find("at most 100000 are supported"), std::string::npos) << p.reason;
}

TEST(tables_binary, one_flipped_payload_byte_is_a_checksum_mismatch) {
  const std::string bytes = write_tables_binary(tables_of(tiny_task));
  for (std::size_t k = runtime::tables_binary_header_size; k < bytes.size(); ++k) {
    std::string bad = bytes;
    bad[k] = static_cast<char>(bad[k] ^ 0x10);
    auto p = problem_of(bad);
    EXPECT_EQ(p.reason, "checksum mismatch: the file is corrupted") << "byte " << k;
  }
  std::string bad_sum = bytes;
  put<std::uint64_t>(bad_sum, 24, get<std::uint64_t>(bytes, 24) + 1);
  EXPECT_EQ(problem_of(bad_sum).reason, "checksum mismatch: the file is corrupted");
}

// The byte offset of the channels count: the task name, dt, the source file and hash come first.
std::size_t channels_count_offset(const runtime::tables& t) {
  return runtime::tables_binary_header_size + 4 + t.task.size() + 8 + 4 + t.source_file.size() + 4 +
         t.source_hash.size();
}

TEST(tables_binary, a_count_beyond_the_remaining_bytes_or_the_limits_is_rejected) {
  const auto t = tables_of(handover_task);
  ASSERT_EQ(t.channels.size(), 3u);
  const std::string bytes = write_tables_binary(t);
  const std::size_t at = channels_count_offset(t);
  ASSERT_EQ(get<std::uint64_t>(bytes, at), 3u);

  std::string big = bytes;
  put<std::uint64_t>(big, at, 19'999);  // within the limit, but fewer than 8 bytes each follow
  fix_header(big);
  auto p = problem_of(big);
  EXPECT_EQ(p.location, "/observation/channels");
  EXPECT_NE(p.reason.find("file ends inside this field: 19999 entries"), std::string::npos)
      << p.reason;

  std::string huge = bytes;
  put<std::uint64_t>(huge, at, std::uint64_t{1} << 60);
  fix_header(huge);
  p = problem_of(huge);
  EXPECT_EQ(p.location, "/observation/channels");
  EXPECT_NE(p.reason.find("at most 20000 are supported"), std::string::npos) << p.reason;

  // A string length beyond the end.
  std::string long_name = bytes;
  put<std::uint32_t>(long_name, runtime::tables_binary_header_size, 0xFFFFFFF0u);
  fix_header(long_name);
  p = problem_of(long_name);
  EXPECT_EQ(p.location, "/task");
  EXPECT_NE(p.reason.find("file ends inside this field: a string of 4294967280 bytes"),
            std::string::npos)
      << p.reason;
}

// handover has no predictors: the payload ends with the last composite's closed (1 byte),
// duration min and max (4 + 4), its source (1) and the predictors count (8).
TEST(tables_binary, enums_and_booleans_out_of_range_are_rejected) {
  const auto t = tables_of(handover_task);
  ASSERT_TRUE(t.predictors.empty());
  const std::string bytes = write_tables_binary(t);
  const std::size_t from = bytes.size() - 8 - 1, closed = from - 8 - 1;
  const std::string last = std::to_string(t.composites.size() - 1);
  ASSERT_EQ(static_cast<int>(bytes[from]), static_cast<int>(t.composites.back().duration_source));

  std::string bad = bytes;
  bad[from] = 3;
  fix_header(bad);
  auto p = problem_of(bad);
  EXPECT_EQ(p.location, "/composites/" + last + "/duration/from");
  EXPECT_NE(p.reason.find("value 3"), std::string::npos) << p.reason;
  EXPECT_NE(p.reason.find("out of range (0 to 2)"), std::string::npos) << p.reason;

  bad = bytes;
  bad[closed] = 2;
  fix_header(bad);
  p = problem_of(bad);
  EXPECT_EQ(p.location, "/composites/" + last + "/closed");
  EXPECT_NE(p.reason.find("a boolean is 0 or 1"), std::string::npos) << p.reason;

  // A predictor kind beyond classifier.
  auto with_predictor = t;
  with_predictor.predictors.push_back({runtime::predictor_kind::motion, "m.pt", "m.pt", {0}, 0, 0});
  std::string pb = write_tables_binary(with_predictor);
  ASSERT_TRUE(load_tables_binary(pb).value);
  const std::size_t kind = bytes.size();  // the payload as before, then the new count
  pb[kind] = 7;
  fix_header(pb);
  p = problem_of(pb);
  EXPECT_EQ(p.location, "/predictors/0/kind");
}

TEST(tables_binary, trailing_bytes_are_rejected) {
  const std::string bytes = write_tables_binary(tables_of(tiny_task));
  auto p = problem_of(bytes + "x");
  EXPECT_NE(p.reason.find("1 trailing bytes after the payload"), std::string::npos) << p.reason;
  // Inside a payload whose header agrees: after the last field.
  std::string inside = bytes + std::string(3, '\0');
  fix_header(inside);
  p = problem_of(inside);
  EXPECT_NE(p.reason.find("3 trailing bytes after the last field"), std::string::npos) << p.reason;
}

TEST(tables_binary, semantic_problems_are_found_by_validate_tables) {
  auto t = tables_of(handover_task);
  t.labels[3].duration.pmf[0] = -0.1;
  auto p = problem_of(write_tables_binary(t));
  EXPECT_EQ(p.location, "/labels/3/duration/pmf/0");
  EXPECT_EQ(p.reason, "probability -0.1 is negative");

  t = tables_of(handover_task);
  t.admissible.masks[1] = 8192;
  p = problem_of(write_tables_binary(t));
  EXPECT_EQ(p.location.rfind("/admissible/masks", 0), 0u) << p.location;

  t = tables_of(handover_task);
  t.labels[0].duration.log_pmf.pop_back();
  p = problem_of(write_tables_binary(t));
  EXPECT_EQ(p.location, "/labels/0/duration/log_pmf");
}

TEST(tables_binary, log_arrays_must_agree_with_their_probabilities) {
  const auto good = tables_of(handover_task);
  const auto& d0 = good.labels[0].duration;
  ASSERT_GT(d0.pmf.size(), 3u);

  auto t = good;
  t.labels[0].duration.log_pmf[2] += 0.15;  // the check's interval is at most 0.12 wide
  auto p = problem_of(write_tables_binary(t));
  EXPECT_EQ(p.location, "/labels/0/duration/log_pmf/2");

  t = good;
  t.labels[0].duration.log_survival[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(problem_of(write_tables_binary(t)).location, "/labels/0/duration/log_survival/1");

  t = good;
  t.labels[0].duration.log_hazard.back() = 0.25;  // log 1 is 0, never positive
  EXPECT_EQ(problem_of(write_tables_binary(t)).location,
            "/labels/0/duration/log_hazard/" + std::to_string(d0.size() - 1));

  t = good;
  ASSERT_LT(t.labels[1].duration.pmf[0], 0.5);
  t.labels[1].duration.log_pmf[0] = std::log10(t.labels[1].duration.pmf[0]);  // not ln
  EXPECT_EQ(problem_of(write_tables_binary(t)).location, "/labels/1/duration/log_pmf/0");

  // A zero probability needs -infinity exactly, and -infinity needs a zero probability. A uniform
  // duration on [0.1 s, 0.3 s] within [0.1 s, 0.5 s] at 10 Hz has no mass on 4 and 5 samples.
  {
    auto z = tables_of(zero_mass_task);
    ASSERT_EQ(z.labels.size(), 1u);
    auto& d = z.labels[0].duration;
    ASSERT_EQ(d.size(), 5u);
    ASSERT_EQ(d.pmf[3], 0.0);
    ASSERT_EQ(d.log_pmf[3], -std::numeric_limits<double>::infinity());
    ASSERT_TRUE(load_tables_binary(write_tables_binary(z)).value);
    d.log_pmf[3] = -800;  // finite but below any double's log: still not a zero's log
    const auto p = problem_of(write_tables_binary(z));
    EXPECT_EQ(p.location, "/labels/0/duration/log_pmf/3");
    EXPECT_NE(p.reason.find("-infinity"), std::string::npos) << p.reason;
  }
  t = good;
  t.labels[0].duration.log_pmf[0] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(problem_of(write_tables_binary(t)).location, "/labels/0/duration/log_pmf/0");

  // Exact logs of subnormal probabilities are accepted, and wrong ones are not.
  for (double tiny : {1e-310, std::numeric_limits<double>::denorm_min(), 1e-300}) {
    SCOPED_TRACE(tiny);
    auto u = good;
    auto& d = u.labels[0].duration;
    d.pmf[1] += d.pmf[0] - tiny;  // move the first entry's mass, keeping the sum
    d.pmf[0] = tiny;
    runtime::derive_duration(d);
    ASSERT_EQ(d.log_pmf[0], std::log(tiny));
    auto loaded = load_tables_binary(write_tables_binary(u));
    EXPECT_TRUE(loaded.value) << loaded.problems.front().message();
    d.log_pmf[0] += 0.15;
    EXPECT_EQ(problem_of(write_tables_binary(u)).location, "/labels/0/duration/log_pmf/0");
    d.log_pmf[0] -= 0.3;
    EXPECT_EQ(problem_of(write_tables_binary(u)).location, "/labels/0/duration/log_pmf/0");
  }
}

TEST(tables_binary, stream_and_composite_none_is_minus_one_only) {
  auto t = tables_of(handover_task);
  const std::size_t give = static_cast<std::size_t>(*t.find_label("give"));
  t.labels[give].stream = -2;
  EXPECT_EQ(problem_of(write_tables_binary(t)).location,
            "/labels/" + std::to_string(give) + "/stream");
  t = tables_of(handover_task);
  t.labels[0].composite = -3;
  EXPECT_EQ(problem_of(write_tables_binary(t)).location, "/labels/0/composite");
}

TEST(tables_binary, strings_must_be_utf8) {
  auto t = tables_of(handover_task);
  t.task = "hand\xC0\x80over";  // an overlong NUL
  auto p = problem_of(write_tables_binary(t));
  EXPECT_EQ(p.location, "/task");
  EXPECT_NE(p.reason.find("not UTF-8"), std::string::npos);
  t.task = "hand\xED\xA0\x80";  // a surrogate
  EXPECT_EQ(problem_of(write_tables_binary(t)).location, "/task");
  t.task = "h\xC3\xA4nd\xF0\x9F\xA4\x9D";  // two- and four-byte forms are fine
  EXPECT_TRUE(load_tables_binary(write_tables_binary(t)).value);
}

TEST(tables_binary, load_tables_file_reads_either_encoding) {
  const auto t = tables_of(handover_task);
  const fs::path dir = fs::temp_directory_path() / "maherp_tables_binary_test";
  fs::create_directories(dir);
  {
    std::ofstream(dir / "t.bin", std::ios::binary) << write_tables_binary(t);
    std::ofstream(dir / "t.json", std::ios::binary) << runtime::write_tables(t);
    std::string corrupt = write_tables_binary(t);
    corrupt[100] = static_cast<char>(corrupt[100] ^ 1);
    std::ofstream(dir / "bad.bin", std::ios::binary) << corrupt;
  }
  auto b = runtime::load_tables_file(dir / "t.bin");
  auto j = runtime::load_tables_file(dir / "t.json");
  auto bad = runtime::load_tables_file(dir / "bad.bin");
  auto missing = runtime::load_tables_file(dir / "missing.bin");
  fs::remove_all(dir);
  ASSERT_TRUE(b.value) << b.problems.front().message();
  ASSERT_TRUE(j.value) << j.problems.front().message();
  EXPECT_TRUE(*b.value == t);
  EXPECT_TRUE(*j.value == t);
  ASSERT_FALSE(bad.problems.empty());
  EXPECT_FALSE(bad.io_error);
  EXPECT_EQ(bad.problems.front().reason, "checksum mismatch: the file is corrupted");
  EXPECT_TRUE(missing.io_error);
}

}  // namespace
}  // namespace maherp::tables_test
