// Model file reader and writer: round trip, and one rejection per validation rule.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "helpers.hpp"
#include "maherp/runtime/model_file.hpp"
#include "maherp/runtime/predictors.hpp"

namespace {

using namespace maherp::runtime;
namespace fs = std::filesystem;

// Builds raw file bytes from a header text and data bytes.
std::string raw(const std::string& header, const std::string& data = "") {
  std::string out(8, '\0');
  std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = char((n >> (8 * i)) & 0xff);
  return out + header + data;
}

std::string floats(std::initializer_list<float> v) {
  std::string s(v.size() * 4, '\0');
  std::memcpy(s.data(), std::data(v), s.size());
  return s;
}

std::string decode_error(const std::string& bytes) {
  auto r = decode_model_file(bytes, "m.safetensors");
  EXPECT_FALSE(r) << "accepted";
  return r.error;
}

TEST(ModelFile, RoundTripKeepsTensorsAndMetadata) {
  model_file m;
  m.metadata["architecture"] = "x";
  m.metadata["seed"] = "7";
  m.put("a", {2, 3}, {1, 2, 3, 4, 5, 6});
  m.put("b", {1}, {-0.5f});
  m.put("empty", {0, 4}, {});
  std::string bytes = encode_model_file(m);
  // The header length is little-endian and the data starts 8-byte aligned.
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[i])) << (8 * i);
  EXPECT_EQ((8 + n) % 8, 0u);
  EXPECT_EQ(bytes.size(), 8 + n + 7 * 4);
  auto r = decode_model_file(bytes, "m");
  ASSERT_TRUE(r) << r.error;
  EXPECT_EQ(r.value->metadata, m.metadata);
  ASSERT_EQ(r.value->tensors.size(), 3u);
  EXPECT_EQ(r.value->find("a")->shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(r.value->find("a")->values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(r.value->find("b")->values, (std::vector<float>{-0.5f}));
  EXPECT_TRUE(r.value->find("empty")->values.empty());
}

TEST(ModelFile, ReadsAHandWrittenFile) {
  // Layout written by hand, as Python's safetensors writes it: offsets relative to the data.
  std::string bytes = raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[4,12]},"v":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"__metadata__":{"k":"v"}})",
                          floats({9, 1, 2}));
  auto r = decode_model_file(bytes, "m");
  ASSERT_TRUE(r) << r.error;
  EXPECT_EQ(r.value->find("w")->values, (std::vector<float>{1, 2}));
  EXPECT_EQ(r.value->find("v")->values, (std::vector<float>{9}));
  EXPECT_EQ(r.value->metadata.at("k"), "v");
}

TEST(ModelFile, RejectsShortFile) { EXPECT_NE(decode_error("abc").find("8-byte header length"), std::string::npos); }

TEST(ModelFile, RejectsHeaderLengthPastTheEnd) {
  std::string b = raw("{}");
  b[0] = char(200);
  EXPECT_NE(decode_error(b).find("runs past the end"), std::string::npos);
}

TEST(ModelFile, RejectsMalformedJson) { EXPECT_NE(decode_error(raw("{\"a\":")).find("not well-formed JSON"), std::string::npos); }

TEST(ModelFile, RejectsNonObjectHeader) { EXPECT_NE(decode_error(raw("[1]")).find("not a JSON object"), std::string::npos); }

TEST(ModelFile, RejectsNonStringMetadata) {
  EXPECT_NE(decode_error(raw(R"({"__metadata__":{"window":100}})")).find("metadata 'window' is not a string"), std::string::npos);
}

TEST(ModelFile, RejectsOtherDtypes) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F16","shape":[1],"data_offsets":[0,2]}})", "ab"));
  EXPECT_NE(e.find("tensor 'w': dtype F16"), std::string::npos) << e;
}

TEST(ModelFile, RejectsBadShape) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", floats({1})));
  EXPECT_NE(e.find("tensor 'w': the shape"), std::string::npos) << e;
}

TEST(ModelFile, RejectsMissingOffsets) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[1]}})", floats({1})));
  EXPECT_NE(e.find("tensor 'w': data_offsets"), std::string::npos) << e;
}

TEST(ModelFile, RejectsOffsetsOutsideTheData) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", floats({1})));
  EXPECT_NE(e.find("tensor 'w': data_offsets [0, 8] lie outside the data (4 bytes)"), std::string::npos) << e;
}

TEST(ModelFile, RejectsSizeNotMatchingShape) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}})", floats({1, 2})));
  EXPECT_NE(e.find("tensor 'w': data_offsets span 4 bytes but the shape needs 8"), std::string::npos) << e;
}

TEST(ModelFile, RejectsOverlappingTensors) {
  auto e = decode_error(raw(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                            floats({1, 2, 3})));
  EXPECT_NE(e.find("tensor 'b': its data overlaps tensor 'a'"), std::string::npos) << e;
}

TEST(ModelFile, RejectsNonFiniteValues) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", floats({1, nan})));
  EXPECT_NE(e.find("tensor 'w': value 1 is not finite"), std::string::npos) << e;
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(decode_model_file(raw(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", floats({inf})), "m"));
}

TEST(ModelFile, MissingFileNamesThePath) {
  auto r = read_model_file("/nonexistent/dir/model.safetensors");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error.find("/nonexistent/dir/model.safetensors: cannot open"), std::string::npos);
}

TEST(ModelFile, WriteIsAtomicAndRefusesInconsistentTensors) {
  fs::path dir = fs::temp_directory_path() / "maherp_model_file_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  model_file m;
  m.put("a", {2}, {1, 2});
  ASSERT_FALSE(write_model_file(dir / "m.safetensors", m));
  auto r = read_model_file(dir / "m.safetensors");
  ASSERT_TRUE(r) << r.error;
  model_file bad;
  bad.tensors.push_back({"w", {3}, {1, 2}});
  auto e = write_model_file(dir / "bad.safetensors", bad);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("tensor 'w' holds 2 values"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "bad.safetensors"));
  // Nothing but the one file is left (no temporary).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

// Architecture-level checks (metadata and tensor list).
model_file valid_forecaster() {
  auto m = maherp::test::transformer_meta(transformer_forecaster_name, 2, 8, 2, 1, 16, 5, 3);
  maherp::test::fill_random(m, 1);
  return m;
}

std::string make_error(model_file m) {
  auto r = make_forecaster(std::move(m), "f.safetensors");
  EXPECT_FALSE(r) << "accepted";
  return r.error;
}

TEST(ModelArchitecture, AcceptsAValidFile) {
  auto r = make_forecaster(valid_forecaster(), "f");
  ASSERT_TRUE(r) << r.error;
  EXPECT_EQ(r.value->get()->info().window, 5);
  EXPECT_EQ(r.value->get()->info().horizon, 3);
}

TEST(ModelArchitecture, RejectsUnknownArchitecture) {
  auto m = valid_forecaster();
  m.metadata["architecture"] = "lstm";
  auto e = make_error(m);
  EXPECT_NE(e.find("f.safetensors: metadata 'architecture' names 'lstm'"), std::string::npos) << e;
}

TEST(ModelArchitecture, RejectsMissingMetadata) {
  auto m = valid_forecaster();
  m.metadata.erase("horizon");
  EXPECT_NE(make_error(m).find("metadata 'horizon'"), std::string::npos);
  m = valid_forecaster();
  m.metadata["labels"] = "[\"a\", 3]";
  EXPECT_NE(make_error(m).find("metadata 'labels'"), std::string::npos);
  m = valid_forecaster();
  m.metadata["heads"] = "3";  // does not divide d_model = 8
  EXPECT_NE(make_error(m).find("metadata 'heads' must divide d_model"), std::string::npos);
  m = valid_forecaster();
  m.metadata["normalisation_std"] = "[1, 0, 1]";
  EXPECT_NE(make_error(m).find("metadata 'normalisation_std' must be positive"), std::string::npos);
}

TEST(ModelArchitecture, RejectsMissingTensor) {
  auto m = valid_forecaster();
  std::erase_if(m.tensors, [](const auto& t) { return t.name == "layers.0.ffn.in.bias"; });
  auto e = make_error(m);
  EXPECT_NE(e.find("tensor 'layers.0.ffn.in.bias' is missing"), std::string::npos) << e;
}

TEST(ModelArchitecture, RejectsWrongShape) {
  auto m = valid_forecaster();
  m.put("label_embedding", {3, 8}, std::vector<float>(24, 0.0f));
  auto e = make_error(m);
  EXPECT_NE(e.find("tensor 'label_embedding' has shape [3, 8] but architecture transformer_forecaster with this metadata needs [2, 8]"),
            std::string::npos)
      << e;
}

TEST(ModelArchitecture, RejectsExtraTensor) {
  auto m = valid_forecaster();
  m.put("stray", {1}, {0.0f});
  EXPECT_NE(make_error(m).find("tensor 'stray' is not part of architecture"), std::string::npos);
}

TEST(ModelArchitecture, RejectsCovarianceNotPositiveDefinite) {
  auto m = valid_forecaster();
  auto* c = m.find("residual_covariance");
  c->values[9] = -1.0f;  // label_1's first diagonal entry
  auto e = make_error(m);
  EXPECT_NE(e.find("tensor 'residual_covariance' of label 'label_1' is not positive definite"), std::string::npos) << e;
}

TEST(ModelArchitecture, RejectsPriorNotADistribution) {
  auto m = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 1, 16, 4, 6);
  maherp::test::fill_random(m, 2);
  m.find("prior")->values = {0.5f, 0.5f, 0.5f};
  auto r = make_classifier(m, "c");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error.find("tensor 'prior' does not sum to 1"), std::string::npos) << r.error;
}

TEST(ModelArchitecture, RejectsKindMismatch) {
  auto m = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 1, 16, 4, 6);
  maherp::test::fill_random(m, 2);
  EXPECT_NE(make_error(m).find("is a classifier, not a forecaster"), std::string::npos);
}

TEST(ModelArchitecture, RegistryListsEveryArchitecture) {
  std::vector<std::string> names;
  for (const auto& a : architectures()) names.emplace_back(a.name);
  EXPECT_EQ(names, (std::vector<std::string>{"transformer_forecaster", "transformer_classifier", "constant_velocity", "dct_ridge"}));
  EXPECT_EQ(find_architecture("nope"), nullptr);
}

}  // namespace
