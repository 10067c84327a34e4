// The data-set files: writer and reader agree, noise is what the manifest says, splits are stable,
// the same seed gives the same bytes, and the reader rejects corrupt manifests and arrays.
#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "maherp/runtime/dataset.hpp"
#include "maherp/sim/dataset_writer.hpp"
#include "../test_files.hpp"

namespace maherp::sim {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return maherp::test::scratch("sim", name); }

using maherp::test::slurp;

void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

struct small_set {
  arm_model arm;
  generation_options gen;
  generation_result result;
  small_set(int threads = 1) {
    gen.labels = {"I_to_C", "C_to_A"};
    gen.per_label = 10;
    gen.threads = threads;
    result = generate(arm, gen);
  }
};

const small_set& shared() {
  static small_set s;
  return s;
}

TEST(Dataset, WriterAndReaderAgree) {
  const auto& s = shared();
  ASSERT_EQ(s.result.failed, 0u);
  fs::path dir = scratch("agree");
  write_options wo;
  wo.csv = true;
  ASSERT_FALSE(write_dataset(dir, s.arm, s.gen, s.result, wo));
  EXPECT_FALSE(runtime::verify_dataset(dir));
  auto m = runtime::read_dataset_manifest(dir);
  ASSERT_TRUE(m) << m.error();
  EXPECT_EQ(m.value->samples, 251u);
  EXPECT_DOUBLE_EQ(m.value->dt, 0.004);
  EXPECT_EQ(m.value->labels, (std::vector<std::string>{"I_to_C", "C_to_A"}));
  EXPECT_EQ(m.value->noise_levels, (std::vector<int>{0, 10, 30, 50}));
  std::vector<std::string> names;
  for (const auto& d : m.value->datasets) names.push_back(d.name);
  EXPECT_EQ(names, (std::vector<std::string>{"D-0", "D-10", "D-30", "D-50", "D-0-10-30"}));

  auto d0 = runtime::load_dataset(dir, "D-0");
  ASSERT_TRUE(d0) << d0.error();
  const auto* ic = d0.value->find("I_to_C");
  ASSERT_TRUE(ic);
  ASSERT_EQ(ic->count, 10u);
  const auto& rec = s.result.labels[0].reaches[4];
  for (int t : {0, 100, 250})
    for (int j = 0; j < 3; ++j) EXPECT_EQ(ic->angle(4, t, j, 251), rec.x[t][j]);
  EXPECT_EQ(ic->target[3 * 4 + 1], rec.target[1]);

  auto pooled = runtime::load_dataset(dir, "D-0-10-30");
  ASSERT_TRUE(pooled) << pooled.error();
  const auto* pc = pooled.value->find("C_to_A");
  ASSERT_EQ(pc->count, 30u);
  EXPECT_EQ(pc->noise[0], 0);
  EXPECT_EQ(pc->noise[10], 10);
  EXPECT_EQ(pc->noise[29], 30);
  EXPECT_EQ(pc->source[17], 7u);
  // The same trajectory indices are in the test split at every level: 10% of 10.
  int tests = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(pc->test[i], pc->test[i + 10]);
    EXPECT_EQ(pc->test[i], pc->test[i + 20]);
    tests += pc->test[i];
  }
  EXPECT_EQ(tests, 1);
  auto missing = runtime::load_dataset(dir, "D-70");
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.error().find("no data set 'D-70'"), std::string::npos);

  // CSV: the layout of the interfaces spec, one row per sample.
  std::ifstream csv(dir / "csv" / "D-0-10-30" / "C_to_A.csv");
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header, "traj,t,q1,q2,q3,wrist_x,wrist_y,wrist_z,target_x,target_y,target_z,split");
  std::size_t rows = 0;
  while (std::getline(csv, row)) ++rows;
  EXPECT_EQ(rows, 30u * 251u);
}

TEST(Dataset, NoiseAmplitudeIsWhatTheManifestSays) {
  const auto& s = shared();
  fs::path dir = scratch("noise");
  ASSERT_FALSE(write_dataset(dir, s.arm, s.gen, s.result, write_options{}));
  auto clean = runtime::load_dataset(dir, "D-0");
  ASSERT_TRUE(clean);
  auto m = runtime::read_dataset_manifest(dir);
  std::string manifest = slurp(dir / "manifest.json");
  EXPECT_NE(manifest.find("\"amplitude\": \"half_width\""), std::string::npos);
  for (int p : {10, 30, 50}) {
    auto noisy = runtime::load_dataset(dir, "D-" + std::to_string(p));
    ASSERT_TRUE(noisy) << noisy.error();
    for (std::size_t li = 0; li < 2; ++li) {
      const auto& c = clean.value->labels[li];
      const auto& n = noisy.value->labels[li];
      for (std::size_t k = 0; k < c.count; ++k) {
        for (int j = 0; j < 3; ++j) {
          double lo = 1e9, hi = -1e9, worst = 0, sum = 0;
          for (int t = 0; t < 251; ++t) {
            lo = std::min(lo, c.angle(k, t, j, 251));
            hi = std::max(hi, c.angle(k, t, j, 251));
          }
          const double half = p / 100.0 * (hi - lo);
          for (int t = 0; t < 251; ++t) {
            double e = n.angle(k, t, j, 251) - c.angle(k, t, j, 251);
            worst = std::max(worst, std::abs(e));
            sum += e;
          }
          EXPECT_LE(worst, half * (1 + 1e-12) + 1e-15);
          EXPECT_GE(worst, 0.9 * half);           // 251 uniform draws nearly reach the bound
          EXPECT_LE(std::abs(sum / 251), 0.2 * half + 1e-15);  // centred
        }
      }
      // Positions stay noise-free.
      EXPECT_EQ(c.wrist, n.wrist);
    }
  }
}

TEST(Dataset, SameSeedSameBytesWhateverTheThreads) {
  const auto& one = shared();
  small_set two(2);
  fs::path a = scratch("seed_a"), b = scratch("seed_b"), c = scratch("seed_c");
  write_options wo;
  wo.csv = true;
  wo.seed = 7;
  ASSERT_FALSE(write_dataset(a, one.arm, one.gen, one.result, wo));
  ASSERT_FALSE(write_dataset(b, two.arm, two.gen, two.result, wo));
  wo.seed = 8;
  ASSERT_FALSE(write_dataset(c, one.arm, one.gen, one.result, wo));
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    ++files;
    auto rel = fs::relative(e.path(), a);
    EXPECT_EQ(slurp(e.path()), slurp(b / rel)) << rel;
  }
  EXPECT_GT(files, 20u);
  EXPECT_NE(slurp(a / "C_to_A" / "q_noise10.f64"), slurp(c / "C_to_A" / "q_noise10.f64"));
  EXPECT_EQ(slurp(a / "C_to_A" / "q.f64"), slurp(c / "C_to_A" / "q.f64"));
}

TEST(Dataset, WriterNeverLeavesAHalfWrittenSet) {
  const auto& s = shared();
  fs::path dir = scratch("existing");
  fs::create_directories(dir);
  spit(dir / "keep.txt", "mine");
  auto e = write_dataset(dir, s.arm, s.gen, s.result, write_options{});
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("not an empty directory"), std::string::npos);
  EXPECT_EQ(slurp(dir / "keep.txt"), "mine");
  generation_result failed = s.result;
  failed.failed = 1;
  fs::path other = scratch("failed");
  const auto refused = write_dataset(other, s.arm, s.gen, failed, write_options{});
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("1 reaches failed"), std::string::npos) << *refused;
  EXPECT_FALSE(fs::exists(other));
  for (const auto& entry : fs::directory_iterator(other.parent_path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

class CorruptDataset : public ::testing::Test {
 protected:
  fs::path dir;
  std::string manifest;
  void SetUp() override {
    const auto& s = shared();
    dir = scratch(::testing::UnitTest::GetInstance()->current_test_info()->name());
    ASSERT_FALSE(write_dataset(dir, s.arm, s.gen, s.result, write_options{}));
    manifest = slurp(dir / "manifest.json");
  }
  std::string error_with_manifest(const std::string& text) {
    spit(dir / "manifest.json", text);
    auto r = runtime::load_dataset(dir, "D-0");
    EXPECT_FALSE(r);
    return r.error();
  }
  std::string replace(std::string from, std::string to) {
    std::string m = manifest;
    auto at = m.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) m.replace(at, from.size(), to);
    return m;
  }
};

TEST_F(CorruptDataset, RejectsBrokenManifests) {
  EXPECT_NE(error_with_manifest("{ not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_with_manifest("[1, 2]").find("must be a JSON object, not an array"), std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"maherp.dataset\"", "\"maherp.tables\"")).find("format"), std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"version\": 1", "\"version\": 2")).find("not supported"), std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"dt\": 0.004", "\"dt\": -1")).find("dt"), std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"samples\": 251", "\"samples\": 250")).find("shape"), std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"per_label\": 10", "\"per_label\": \"ten\""))
                .find("/per_label: must be an integer, not a string"),
            std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"file\": \"I_to_C/q.f64\"", "\"file\": \"../../etc/passwd\""))
                .find("relative path"), std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"dtype\": \"float64\"", "\"dtype\": \"int8\"")).find("dtype"),
            std::string::npos);
  EXPECT_NE(error_with_manifest(replace("\"name\": \"wrist\"", "\"name\": \"elbow\"")).find("no array 'wrist'"),
            std::string::npos);
  EXPECT_NE(error_with_manifest("{}").find("missing required field 'format'"), std::string::npos);
  // Missing manifest.
  fs::remove(dir / "manifest.json");
  auto r = runtime::load_dataset(dir, "D-0");
  EXPECT_FALSE(r);
  EXPECT_NE(r.error().find("cannot read '" + (dir / "manifest.json").string() + "'"),
            std::string::npos)
      << r.error();
}

TEST_F(CorruptDataset, ReportsEveryManifestProblemAtItsPointer) {
  std::string m = replace("\"dtype\": \"float64\"", "\"dtype\": \"int8\"");
  auto at = m.find("\"samples\": 251");
  ASSERT_NE(at, std::string::npos);
  m.replace(at, 14, "\"samples\": 251, \"samples\": 251, \"colour\": 1");
  const std::string e = error_with_manifest(m);
  const std::string file = "'" + (dir / "manifest.json").string() + "': ";
  // One line per problem, each naming the file and the field's JSON pointer.
  EXPECT_NE(e.find(file + "/samples: duplicate key 'samples'"), std::string::npos) << e;
  EXPECT_NE(e.find(file + "/colour: unknown field 'colour'"), std::string::npos) << e;
  EXPECT_NE(e.find(file + "/arrays/0/dtype: dtype is 'int8'"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 2) << e;
  // A syntax error is located by line and column.
  EXPECT_NE(error_with_manifest("{\n  \"version\" 1\n}").find("line 2, column 13"),
            std::string::npos);
}

TEST_F(CorruptDataset, RejectsTruncatedAndAlteredArrays) {
  fs::path q = dir / "I_to_C" / "q.f64";
  std::string bytes = slurp(q);
  spit(q, bytes.substr(0, bytes.size() - 8));
  auto r = runtime::load_dataset(dir, "D-0");
  EXPECT_FALSE(r);
  EXPECT_NE(r.error().find("bytes"), std::string::npos) << r.error();
  std::string altered = bytes;
  altered[1000] = static_cast<char>(altered[1000] ^ 0x01);
  spit(q, altered);
  r = runtime::load_dataset(dir, "D-0");
  EXPECT_FALSE(r);
  EXPECT_NE(r.error().find("checksum"), std::string::npos) << r.error();
  fs::remove(q);
  r = runtime::load_dataset(dir, "D-0");
  EXPECT_FALSE(r);
  EXPECT_NE(r.error().find("cannot read"), std::string::npos) << r.error();
  EXPECT_TRUE(runtime::verify_dataset(dir));
}

TEST_F(CorruptDataset, SurvivesArbitraryByteDamageToTheManifest) {
  // Flip bytes all over the manifest: every outcome is a value or a message, never a crash.
  for (std::size_t i = 0; i < manifest.size(); i += 97) {
    std::string m = manifest;
    m[i] = static_cast<char>(m[i] ^ 0x5a);
    spit(dir / "manifest.json", m);
    auto r = runtime::load_dataset(dir, "D-0");
    if (!r) EXPECT_FALSE(r.error().empty());
  }
}

// A frozen data set written by hand from docs/datasets.md (tests/unit/sim/frozen/): one label, two
// trajectories of three samples, noise levels 0 and 10. The arrays hold q[k][t][j] = k + t/10 +
// j/100 (D-10: plus 0.001), wrist = q + 0.5, two targets; the checksums are FNV-1a of the bytes.
// The reader must give back exactly these values, so that a writer and reader that agree on a
// wrong layout (element order, endianness, split semantics) fail.
TEST(Dataset, FrozenHandWrittenSetReadsAsDocumented) {
  const fs::path dir = fs::path(MAHERP_SOURCE_DIR) / "tests/unit/sim/frozen";
  const auto m = runtime::read_dataset_manifest(dir);
  ASSERT_TRUE(m) << m.error();
  EXPECT_EQ(m.value->version, 1);
  EXPECT_EQ(m.value->dt, 0.004);
  EXPECT_EQ(m.value->samples, 3u);
  EXPECT_EQ(m.value->per_label, 2u);
  EXPECT_EQ(m.value->seed, 7u);
  EXPECT_EQ(m.value->joints, (std::vector<std::string>{"q1", "q2", "q3"}));
  EXPECT_EQ(m.value->labels, std::vector<std::string>{"I_to_A"});
  EXPECT_EQ(m.value->noise_levels, (std::vector<int>{0, 10}));
  ASSERT_EQ(m.value->datasets.size(), 2u);
  EXPECT_EQ(m.value->datasets[1].name, "D-10");
  EXPECT_EQ(m.value->datasets[1].noise, std::vector<int>{10});
  ASSERT_EQ(m.value->test.size(), 1u);
  EXPECT_EQ(m.value->test[0], std::vector<std::size_t>{1});
  const auto* q10 = m.value->find("I_to_A", "q", 10);
  ASSERT_NE(q10, nullptr);
  EXPECT_EQ(q10->file, "I_to_A/q_noise10.f64");
  EXPECT_EQ(q10->dtype, "float64");
  EXPECT_EQ(q10->shape, (std::vector<std::size_t>{2, 3, 3}));
  EXPECT_EQ(q10->checksum, "fnv1a64:492ce3c8e0543cac");
  EXPECT_EQ(runtime::checksum_string(runtime::fnv1a64(slurp(dir / q10->file))), q10->checksum);
  EXPECT_EQ(runtime::fnv1a64(""), 0xcbf29ce484222325ull);  // the documented offset basis
  EXPECT_EQ(runtime::fnv1a64("a"), 0xaf63dc4c8601ec8cull);  // FNV-1a 64 of "a" (published)

  for (const int noise : {0, 10}) {
    SCOPED_TRACE(noise);
    const auto d = runtime::load_dataset(dir, noise == 0 ? "D-0" : "D-10");
    ASSERT_TRUE(d) << d.error();
    EXPECT_EQ(d.value->samples, 3u);
    const auto* l = d.value->find("I_to_A");
    ASSERT_NE(l, nullptr);
    ASSERT_EQ(l->count, 2u);
    for (std::size_t k = 0; k < 2; ++k)
      for (std::size_t t = 0; t < 3; ++t)
        for (std::size_t j = 0; j < 3; ++j) {
          const double q = static_cast<double>(k) + 0.1 * static_cast<double>(t) +
                           0.01 * static_cast<double>(j);
          EXPECT_EQ(l->angle(k, t, j, 3), q + (noise ? 0.001 : 0.0)) << k << "," << t << "," << j;
          EXPECT_EQ(l->wrist[(k * 3 + t) * 3 + j], 0.5 + q);
        }
    EXPECT_EQ(l->target, (std::vector<double>{0.2, -0.3, 0.15, 0.25, -0.3, 0.15}));
    EXPECT_EQ(l->noise, (std::vector<int>{noise, noise}));
    EXPECT_EQ(l->source, (std::vector<std::size_t>{0, 1}));
    EXPECT_EQ(l->test, (std::vector<bool>{false, true}));
  }
}

TEST(Dataset, SplitIsDeterministicAndTenPercent) {
  auto a = test_split(1000, 0.1, 1, "I_to_A");
  EXPECT_EQ(a.size(), 100u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(a, test_split(1000, 0.1, 1, "I_to_A"));
  EXPECT_NE(a, test_split(1000, 0.1, 2, "I_to_A"));
  EXPECT_NE(a, test_split(1000, 0.1, 1, "I_to_B"));
}

}  // namespace
}  // namespace maherp::sim
